"""Interactive task planning (Sec. III): the person in the loop, in their own words.

- ``session``: :class:`Session`, one person, one world, one embedded planner; ``apply(text)``
  answers a :class:`Reply`; the state is plain data and the session stores as JSON.
- ``commands``: the command words and the person's labels, read forgivingly.
- ``goal``: the person's goal symbol refined to a ground vertex.
- ``report``: plans told in the person's words (PlanDown, then PlanUp; readings).
- ``state``: what a session remembers between commands.
- ``conversations``: the paper's two conversations as scripts.

>>> from multihier.world import load_example
>>> session = Session(load_example("office"))
>>> session.apply("avoid Hall").ok
False
"""

from multihier.interaction.commands import CommandError, Verb, Vocabulary, parse_command
from multihier.interaction.report import Report, Reporter, render
from multihier.interaction.session import DEFAULT_PLANNER, Session, SessionError
from multihier.interaction.state import Option, Reply, SessionState

__all__ = [
    "DEFAULT_PLANNER",
    "CommandError",
    "Option",
    "Reply",
    "Report",
    "Reporter",
    "Session",
    "SessionError",
    "SessionState",
    "Verb",
    "Vocabulary",
    "parse_command",
    "render",
]
