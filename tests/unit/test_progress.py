"""Progress lines never end a command: a reader that went away only silences them."""

import io
import sys

from emseat_sym.progress import say


class _GoneReader(io.StringIO):
    def write(self, text):
        raise BrokenPipeError(32, "Broken pipe")


def test_a_broken_progress_pipe_silences_the_lines(monkeypatch):
    monkeypatch.setattr(sys, "stderr", _GoneReader())
    say(True, "deriving ...")                  # no exception
    assert sys.stderr is not None and not isinstance(sys.stderr, _GoneReader)
    say(True, "still going")                  # written nowhere, never to stdout
    sys.stderr.close()


def test_no_progress_no_output(capsys):
    say(False, "hidden")
    assert capsys.readouterr() == ("", "")
