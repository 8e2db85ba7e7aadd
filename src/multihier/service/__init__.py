"""The planning service (HTTP, FastAPI): many people, their own hierarchies, durable sessions.

- ``app``: :func:`create_app` — the application over a database URL, with its error answers.
- ``store``: the SQLAlchemy Core tables and the migrations (``schema_version``).
- ``auth``: bearer tokens, kept hashed; :func:`add_person`.
- ``deps``: what routes depend on (context, the person, an admin), as ``Annotated`` aliases.
- ``limits``: body size limits (413).
- ``worldtext``: world files checked on upload; a person's world of one of their hierarchies.
- ``schemas``: request and response bodies.
- ``routes``: one module per resource (worlds, people, hierarchies, sessions).
"""

from multihier.service.app import create_app

__all__ = ["create_app"]
