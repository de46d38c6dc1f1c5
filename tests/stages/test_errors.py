"""InputError crosses process boundaries intact (parallel runner, Dask)."""

from __future__ import annotations

import pickle

from stages.errors import InputError, NotImplementedStage


def test_input_error_pickles() -> None:
    for exc in (InputError("a.csv", "bad\nrow 3"), InputError(None, "usage")):
        back = pickle.loads(pickle.dumps(exc))
        assert type(back) is InputError
        assert (back.path, back.message, back.line()) == (exc.path, exc.message, exc.line())
        assert "\n" not in back.line()


def test_not_implemented_pickles() -> None:
    back = pickle.loads(pickle.dumps(NotImplementedStage("evaluate")))
    assert type(back) is NotImplementedStage and back.line() == "evaluate: not implemented yet"
