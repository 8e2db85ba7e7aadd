"""The web page: ``GET /`` is the page (``web/index.html``), ``GET /static/NAME`` its scripts,
style sheet and images, each with its content type. The files are package data of
``multihier.service``, written by us (no build step, no third-party code); the page talks to
the service's JSON resources with the token the person signs in with.
"""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter
from fastapi.responses import Response

from multihier.service.errors import NotFoundError

#: Where the page's files are.
WEB_DIR = Path(__file__).resolve().parent.parent / "web"

#: The content type of each kind of file the page is made of.
CONTENT_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".svg": "image/svg+xml",
    ".png": "image/png",
    ".ico": "image/x-icon",
}

#: The page loads only what the service itself serves.
_POLICY = (
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
    "connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'"
)

router = APIRouter(tags=["web page"], include_in_schema=False)


def web_file(name: str) -> tuple[bytes, str]:
    """The bytes and content type of the page's file ``name``; raises :class:`NotFoundError`
    for a name that is not one of its files (no sub-folders, only the known kinds)."""
    path = WEB_DIR / name
    kind = CONTENT_TYPES.get(path.suffix)
    if kind is None or "/" in name or "\\" in name or name.startswith(".") or not path.is_file():
        raise NotFoundError(f"no file {name!r} of the web page")
    return path.read_bytes(), kind


def _answer(name: str) -> Response:
    body, kind = web_file(name)
    headers = {"Cache-Control": "no-cache", "X-Content-Type-Options": "nosniff"}
    if kind.startswith("text/html"):
        headers["Content-Security-Policy"] = _POLICY
    return Response(body, media_type=kind, headers=headers)


@router.get("/")
def page() -> Response:
    """The web page."""
    return _answer("index.html")


@router.get("/static/{name}")
def static(name: str) -> Response:
    """One of the page's files, with its content type (404 for anything else)."""
    return _answer(name)
