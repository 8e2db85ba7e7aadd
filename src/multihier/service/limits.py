"""Body size limits: an ASGI middleware that answers 413 before a route sees a large body."""

from __future__ import annotations

import json
from collections.abc import Callable

from starlette.types import ASGIApp, Message, Receive, Scope, Send

#: A body limit in bytes for a request's method and path.
LimitOf = Callable[[str, str], int]

KB = 1024
MB = 1024 * KB


def default_limit(method: str, path: str) -> int:
    """2 MB for a world upload, 16 KB for a session operation, 256 KB for anything else."""
    if method == "POST" and path.rstrip("/") == "/worlds":
        return 2 * MB
    if method == "POST" and path.startswith("/sessions/") and path.endswith("/operations"):
        return 16 * KB
    return 256 * KB


class BodyLimit:
    """Refuses (413, ``{"detail": ...}``) a body longer than ``limit_of(method, path)``,
    whether its length is declared or not; otherwise hands the body on unchanged."""

    def __init__(self, app: ASGIApp, limit_of: LimitOf = default_limit) -> None:
        self.app = app
        self.limit_of = limit_of

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        limit = self.limit_of(scope["method"], scope["path"])
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    declared = 0
                if declared > limit:
                    await _refuse(send, limit)
                    return
        chunks: list[bytes] = []
        size = 0
        more = True
        while more:
            message = await receive()
            if message["type"] != "http.request":
                break
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > limit:
                await _refuse(send, limit)
                return
            chunks.append(chunk)
            more = bool(message.get("more_body", False))
        body = b"".join(chunks)
        sent = False

        async def replay() -> Message:
            nonlocal sent
            if not sent:
                sent = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)


async def _refuse(send: Send, limit: int) -> None:
    body = json.dumps({"detail": f"request body too large (at most {limit} bytes here)"})
    await send(
        {
            "type": "http.response.start",
            "status": 413,
            "headers": [(b"content-type", b"application/json")],
        }
    )
    await send({"type": "http.response.body", "body": body.encode("utf-8")})
