"""/docs (Swagger UI) and /redoc with their scripts and styles served by the studio itself.

FastAPI's own pages load them from a CDN, so with no network /docs was blank. The files come
from the installed ``fastapi-offline`` package (its ``static`` folder: swagger-ui-bundle.js,
swagger-ui.css, redoc.standalone.js, favicon.png)."""

from __future__ import annotations

from importlib.resources import files

from fastapi import FastAPI, Request
from fastapi.openapi.docs import (
    get_redoc_html,
    get_swagger_ui_html,
    get_swagger_ui_oauth2_redirect_html,
)
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles

STATIC_URL = "/static-offline-docs"


def serve_docs_offline(app: FastAPI) -> None:
    """Replace ``app``'s /docs, its OAuth redirect and /redoc by pages whose assets ``app``
    serves under STATIC_URL."""
    docs, redoc = app.docs_url, app.redoc_url
    redirect = app.swagger_ui_oauth2_redirect_url
    ours = {docs, redoc, redirect} - {None}
    app.router.routes[:] = [r for r in app.router.routes if getattr(r, "path", None) not in ours]
    static = str(files("fastapi_offline") / "static")
    app.mount(STATIC_URL, StaticFiles(directory=static), name="static-offline-docs")
    openapi = app.openapi_url or "/openapi.json"

    if docs is not None:

        @app.get(docs, include_in_schema=False)
        async def _swagger(request: Request) -> HTMLResponse:
            root = request.scope.get("root_path", "")
            return get_swagger_ui_html(
                openapi_url=f"{root}{openapi}",
                title=f"{app.title} - Swagger UI",
                oauth2_redirect_url=redirect,
                swagger_js_url=f"{root}{STATIC_URL}/swagger-ui-bundle.js",
                swagger_css_url=f"{root}{STATIC_URL}/swagger-ui.css",
                swagger_favicon_url=f"{root}{STATIC_URL}/favicon.png",
                swagger_ui_parameters=app.swagger_ui_parameters,
            )

        if redirect is not None:

            @app.get(redirect, include_in_schema=False)
            async def _redirect() -> HTMLResponse:
                return get_swagger_ui_oauth2_redirect_html()

    if redoc is not None:

        @app.get(redoc, include_in_schema=False)
        async def _redoc(request: Request) -> HTMLResponse:
            root = request.scope.get("root_path", "")
            return get_redoc_html(
                openapi_url=f"{root}{openapi}",
                title=f"{app.title} - ReDoc",
                redoc_js_url=f"{root}{STATIC_URL}/redoc.standalone.js",
                redoc_favicon_url=f"{root}{STATIC_URL}/favicon.png",
                with_google_fonts=False,
            )
