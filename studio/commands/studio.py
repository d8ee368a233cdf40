"""`roombots studio`: the browser studio (viser) and its REST API (FastAPI) in one process."""

from __future__ import annotations

import argparse
import secrets
import threading

from studio.core.library import default_db_path

FIRST_LOOK = "chair"
"""The template a newcomer finds designed, with its recipe, when the studio opens."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("studio", help="start the browser design studio and its REST API")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8080, help="viser UI port (default 8080)")
    p.add_argument("--api-port", type=int, default=8000, help="REST API port (default 8000)")
    p.add_argument("--db", default=None, help=f"design library file (default {default_db_path()})")
    p.add_argument("--headless", action="store_true", help="run the REST API only, no UI")
    p.add_argument(
        "--allow-host",
        action="append",
        default=[],
        metavar="NAME",
        help="also answer API requests for this Host name (repeatable; the loopback names and "
        "--host are always allowed)",
    )
    p.add_argument(
        "--token",
        default=None,
        help="the token UI and API requests must carry (Authorization: Bearer TOKEN, or the "
        "cookie the printed ?token= links set); one is made and printed when --host is not "
        "loopback and none is given",
    )
    p.add_argument(
        "--no-environment",
        action="store_true",
        help="no HDRI lighting (faster in software-rendered browsers)",
    )
    p.add_argument(
        "--empty",
        action="store_true",
        help=f"open with an empty design (default: the {FIRST_LOOK} template, designed)",
    )
    p.add_argument(
        "--no-warmup",
        action="store_true",
        help="do not fill the caches of a first assembly in the background at start",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from studio.cli import UsageError
    from studio.core.warmup import start_warmup
    from studio.web.guards import is_loopback
    from studio.web.server import start_studio

    for name in ("port", "api_port"):
        value = getattr(args, name)
        if not 0 <= value <= 65535:
            raise UsageError(f"--{name.replace('_', '-')} must be 0..65535, got {value}")
    token = args.token
    if token is None and not is_loopback(args.host):
        token = secrets.token_urlsafe(24)
    if token is not None and len(token) < 16:
        raise UsageError("--token must be at least 16 characters")
    try:
        studio = start_studio(
            args.host,
            args.port,
            args.api_port,
            args.db,
            args.headless,
            environment=not args.no_environment,
            allow_hosts=args.allow_host,
            token=token,
            first_look=None if args.empty else FIRST_LOOK,
        )
    except OSError as exc:
        raise UsageError(str(exc)) from exc
    # with a token, the links carry it: opening one sets the cookie a browser then sends
    link = f"?token={token}" if token is not None else ""
    warm = None if args.no_warmup else start_warmup()
    if studio.ui is not None:
        print(f"Studio UI:  http://{args.host}:{studio.ui.port}/{link}", flush=True)  # type: ignore[attr-defined]
    print(f"REST API:   http://{args.host}:{studio.api.port}/docs{link}", flush=True)
    if token is not None:
        print(f"Token:      {token}  (scripts: send Authorization: Bearer TOKEN)", flush=True)
    print(f"Library:    {studio.library.path}", flush=True)
    print("Press Ctrl+C to stop.", flush=True)
    try:
        threading.Event().wait()
    except KeyboardInterrupt:
        pass
    finally:
        if warm is not None and warm.poll() is None:
            warm.kill()
        studio.stop()
    return 0
