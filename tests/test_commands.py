"""The person's words: command words and symbols, read forgivingly (interaction/commands.py)."""

from __future__ import annotations

import pytest

from multihier.errors import UnknownSymbolError
from multihier.interaction.commands import (
    HELP,
    CommandError,
    Verb,
    Vocabulary,
    help_text,
    normalise,
    parse_command,
)
from multihier.world import World, load_example


@pytest.fixture(scope="module")
def office() -> World:
    return load_example("office")


@pytest.fixture(scope="module")
def wheelchair() -> World:
    return load_example("wheelchair")


@pytest.fixture(scope="module")
def employee(office: World) -> Vocabulary:
    return Vocabulary(office.model, office.model.hierarchy("employee"))


@pytest.fixture(scope="module")
def user(wheelchair: World) -> Vocabulary:
    return Vocabulary(wheelchair.model, wheelchair.model.hierarchy("user"))


# -- command words -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "verb", "words"),
    [
        ("go to Sam's Office", Verb.GO, ("Sam's Office",)),
        ("GO TO 'Room 9'.", Verb.GO, ("Room 9",)),
        ("goto room 9", Verb.GO, ("room 9",)),
        ("go Desk", Verb.GO, ("Desk",)),
        ("please go to the Hall", Verb.GO, ("the Hall",)),
        ("avoid West Corridor, Room 2", Verb.AVOID, ("West Corridor", "Room 2")),
        ("reject Door 11", Verb.AVOID, ("Door 11",)),
        (
            "via Hall, East Corridor; Sam's Office",
            Verb.VIA,
            ("Hall", "East Corridor", "Sam's Office"),
        ),
        ("choose Mary", Verb.CHOOSE, ("Mary",)),
        ("Another!", Verb.ANOTHER, ()),
        ("more detail", Verb.DETAIL, ()),
        ("deeper", Verb.DEEPER, ()),
        ("accept.", Verb.ACCEPT, ()),
        ("finish", Verb.FINISH, ()),
        ("undo", Verb.UNDO, ()),
        ("show", Verb.SHOW, ()),
        ("table", Verb.TABLE, ()),
        ("help", Verb.HELP, ()),
        ("?", Verb.HELP, ()),
    ],
)
def test_command_words(text: str, verb: Verb, words: tuple[str, ...]) -> None:
    command = parse_command(text)
    assert command.verb is verb
    assert command.words == words
    assert command.text == text
    assert command.note == ""


def test_a_small_typo_in_a_command_word_is_corrected_and_said() -> None:
    command = parse_command("acept")
    assert command.verb is Verb.ACCEPT
    assert "acept" in command.note
    assert parse_command("anotehr").verb is Verb.ANOTHER


def test_finishing_is_never_guessed() -> None:
    with pytest.raises(CommandError) as err:
        parse_command("finsh")
    assert "finish" in err.value.suggestions


def test_an_unknown_command_word_suggests_the_closest() -> None:
    with pytest.raises(CommandError) as err:
        parse_command("detial the plan")
    assert "detail" in str(err.value)
    with pytest.raises(CommandError) as err:
        parse_command("xyzzy")
    assert "unknown command 'xyzzy'" in str(err.value)
    assert set(err.value.suggestions) <= {v.value for v in Verb}


@pytest.mark.parametrize("text", ["go to", "avoid", "via , ,", "choose  "])
def test_a_command_without_its_symbols_says_what_it_needs(text: str) -> None:
    with pytest.raises(CommandError) as err:
        parse_command(text)
    assert "needs" in str(err.value)


def test_a_command_that_takes_nothing_refuses_more() -> None:
    with pytest.raises(CommandError) as err:
        parse_command("accept the plan")
    assert "takes nothing more" in str(err.value)


def test_empty_text_is_refused() -> None:
    with pytest.raises(CommandError):
        parse_command("   ")


def test_help_lists_every_command_word() -> None:
    text = help_text()
    assert set(HELP) == set(Verb)
    for usage, _ in HELP.values():
        assert usage in text
    assert len(text.splitlines()) == len(Verb)


def test_normalise_forgives_case_quotes_and_punctuation() -> None:
    assert normalise("Sam\u2019s  OFFICE!") == normalise("sams office") == "sams office"
    assert normalise("East-Corridor") == normalise("east corridor")
    assert normalise("Room3") == normalise("room 3") == "room 3"


# -- symbols -----------------------------------------------------------------------------------


def test_labels_of_every_level_and_of_the_ground(employee: Vocabulary) -> None:
    hall = employee.resolve("Hall")
    assert (hall.hierarchy, hall.symbol, hall.level) == ("employee", "hall", 1)
    west = employee.resolve("west")
    assert (west.symbol, west.level) == ("west", 2)
    assert employee.resolve("Office").level == 3
    door = employee.resolve("Hall's door")
    assert (door.hierarchy, door.symbol, door.level) == (None, "h2", 0)
    assert employee.ground_of(employee.resolve("Sam's Office")) == {"l1", "l2", "l3"}


def test_words_are_matched_forgivingly(employee: Vocabulary) -> None:
    for typed in ("SAMS OFFICE", "'Sam's Office'", "sam\u2019s office", "Sam's-Office."):
        assert employee.resolve(typed).symbol == "sams-office", typed
    assert employee.resolve("room3").symbol == "room3"
    assert employee.resolve("east-corr idor").symbol == "east-corridor"


def test_ids_of_any_hierarchy_are_understood_exactly(employee: Vocabulary) -> None:
    b4 = employee.resolve("b4")
    assert (b4.hierarchy, b4.symbol, b4.level) == ("planning", "b4", 2)
    assert employee.resolve("l2").symbol == "l2"


def test_a_small_typo_is_corrected_and_said(employee: Vocabulary) -> None:
    found = employee.resolve("Sam's Ofice")
    assert found.symbol == "sams-office"
    assert "Sam's Ofice" in found.note
    assert "Sam's Office" in found.note


def test_digits_are_never_guessed(user: Vocabulary) -> None:
    with pytest.raises(UnknownSymbolError) as err:
        user.resolve("Room 19")
    assert err.value.suggestions  # did you mean ...
    assert all("Room" in s for s in err.value.suggestions)


def test_an_unknown_symbol_says_did_you_mean(user: Vocabulary) -> None:
    with pytest.raises(UnknownSymbolError) as err:
        user.resolve("Coridor")
    assert "did you mean" in str(err.value)
    assert any(s.startswith("Corridor") for s in err.value.suggestions)
    with pytest.raises(UnknownSymbolError) as err:
        user.resolve("the moon")
    assert "the moon" in str(err.value)


def test_people_and_things_are_the_users_level_one_symbols(user: Vocabulary) -> None:
    mary = user.resolve("mary")
    assert (mary.hierarchy, mary.level, mary.label) == ("user", 1, "Mary")
    assert user.ground_of(mary) == {"mary"}
    assert user.resolve("Door 11").symbol == "door11"


def test_lists_split_at_commas_and_and_or_between_known_labels(employee: Vocabulary) -> None:
    expected = ["west-corridor", "room2"]
    for pieces in (
        ["West Corridor", "Room 2"],
        ["West Corridor and Room 2"],
        ["west corridor room 2"],
    ):
        assert [m.symbol for m in employee.resolve_all(pieces)] == expected, pieces
    three = employee.resolve_all(["Hall East Corridor Sam's Office"])
    assert [m.symbol for m in three] == ["hall", "east-corridor", "sams-office"]


def test_a_label_with_and_inside_stays_whole(user: Vocabulary) -> None:
    (corner,) = user.resolve_all(["corner of Corridors 1 and 2"])
    assert corner.symbol == "w1"


def test_an_unknown_piece_in_a_list_is_the_error(employee: Vocabulary) -> None:
    with pytest.raises(UnknownSymbolError) as err:
        employee.resolve_all(["Hall", "Narnia"])
    assert err.value.symbol == "Narnia"


def test_completion_labels(user: Vocabulary) -> None:
    labels = user.labels()
    for word in ("Room 9", "Corridor 2", "Mary", "KeyBox", "Desk", "Door 11"):
        assert word in labels


def test_the_article_is_forgiven(employee: Vocabulary) -> None:
    assert employee.resolve("the Hall").symbol == "hall"
    assert employee.resolve(parse_command("please go to the Hall").words[0]).symbol == "hall"


def test_an_unknown_command_word_suggests_only_close_words() -> None:
    with pytest.raises(CommandError) as close:
        parse_command("fnish")  # never guessed: finishing is not undone
    assert "did you mean 'finish'" in str(close.value)
    with pytest.raises(CommandError) as far:
        parse_command("frobnicate")
    assert "did you mean" not in str(far.value)
    assert "the commands are" in str(far.value)
    assert "another" in str(far.value)
