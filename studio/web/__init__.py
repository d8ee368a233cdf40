"""The studio served: the REST API (FastAPI) and the server that runs it beside the viser UI."""

from __future__ import annotations

from studio.web.api import MAX_BODY_BYTES, BodyLimit, create_app
from studio.web.server import ApiServer, Studio, start_api, start_studio

__all__ = [
    "ApiServer",
    "BodyLimit",
    "MAX_BODY_BYTES",
    "Studio",
    "create_app",
    "start_api",
    "start_studio",
]
