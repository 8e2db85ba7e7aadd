"""The paper's two conversations, as the commands a person types (Sec. III-B and IV).

``multihier demo`` plays them, the acceptance tests script them, and the latency benchmark
times them.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Conversation:
    """A scripted conversation: the world, the person, what the text tells, the commands."""

    world: str
    person: str
    title: str
    story: str
    commands: tuple[str, ...]


OFFICE = Conversation(
    world="office",
    person="employee",
    title="Sec. III-B: the mail clerk sends the robot to Sam's office",
    story=(
        "The mail clerk at the Hall gives the robot an envelope for Sam. He rejects the West "
        "Corridor and Room 2 (crowded today), then suggests the way himself."
    ),
    commands=(
        "go to Sam's Office",
        "table",
        "avoid West Corridor, Room 2",
        "via Hall, East Corridor, Sam's Office",
        "finish",
    ),
)

WHEELCHAIR = Conversation(
    world="wheelchair",
    person="user",
    title="Sec. IV: the wheelchair user goes from his office to Room 9, which is locked",
    story=(
        "The user asks for another plan to mix with his workmates; Peter is out at a meeting, "
        "so another one; he would rather not meet Mark, so he chooses Mary, and then avoids "
        "passing Door 11, close to Mark's office."
    ),
    commands=(
        "go to Room 9",
        "another",
        "another",
        "choose Mary",
        "avoid Door 11",
        "finish",
    ),
)

PAPER = (OFFICE, WHEELCHAIR)
"""Both conversations, in the order of the paper."""
