"""Interactive task planning (Sec. III): the person in the loop, in their own words.

- ``session``: :class:`Session`, one person, one world, one embedded planner; ``apply(text)``
  answers a :class:`Reply`; the state is plain data and the session stores as JSON.
- ``commands``: the command words and the person's labels, read forgivingly.
- ``goal``: the person's goal symbol refined to a ground vertex.
- ``report``: what a person is shown of a plan, as data and as text.
- ``reporter``: how a plan is told in the person's words (PlanDown, PlanUp, readings).
- ``state``: what a session remembers between commands.
- ``faithful``: whether an abstract plan says something true about the task.
- ``planner``: the session's embedded planner, remembered, optimal where it is cheap.
- ``conversations``: the paper's two conversations as scripts.

>>> from multihier.world import load_example
>>> session = Session(load_example("office"))
>>> session.apply("avoid Hall").ok
False
"""

from multihier.interaction.commands import CommandError, Verb, Vocabulary, parse_command
from multihier.interaction.planner import DEFAULT_PLANNER
from multihier.interaction.report import Report, render
from multihier.interaction.reporter import Reporter
from multihier.interaction.session import Session, SessionError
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
