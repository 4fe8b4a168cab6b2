"""Property-based tests (hypothesis) of every reader, in the normal run: any input, made by
damaging a real or hostile seed or drawn from nothing, is accepted or refused with the
project's one-line error; no reader lets another exception out (issue 13, item 6).
The long coverage-guided run of the same targets is ``make fuzz`` (scripts/fuzz.py)."""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.hardening import fuzzing

# examples per reader, sized so the whole file runs in about half a minute
EXAMPLES = {"kit": 120, "song": 150, "song+kit": 150, "vrml": 120, "sample": 120,
            "midi": 150, "hydrogen-kit": 150, "hydrogen-song": 120, "groovescribe": 200}
TOKENS = [b"=", b"[", b"]", b"{", b"}", b'"', b"\n", b",", b"1e999", b"nan", b"-1",
          b"9" * 30, b"[[parts]]", b"[[blocks]]", b"..", b"/", b"\x00", b"\xff", b"DEF ",
          b"USE ", b"Inline", b"coordIndex", b" [ ", b"\\u0000", b"inf"]


@st.composite
def damaged(draw, reader: str) -> bytes:
    pool = fuzzing.seeds(reader)
    if draw(st.integers(0, 9)) == 0:
        return draw(st.binary(max_size=512))  # from nothing
    data = bytearray(draw(st.sampled_from(pool)))
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, len(data)))
        how = draw(st.integers(0, 3))
        if how == 0 and data:
            data[min(i, len(data) - 1)] = draw(st.integers(0, 255))
        elif how == 1:
            data[i:i] = draw(st.sampled_from(TOKENS))
        elif how == 2:
            del data[i:i + draw(st.integers(1, 200))]
        else:
            src = draw(st.sampled_from(pool))
            j = draw(st.integers(0, len(src)))
            data[i:i] = src[j:j + draw(st.integers(1, 300))]
    return bytes(data)


@pytest.fixture(scope="module")
def workspaces():
    made = {}
    yield made
    for ws in made.values():
        ws.close()


@pytest.mark.parametrize("reader", list(fuzzing.TARGETS))
def test_reader_accepts_or_refuses_in_one_line(reader, workspaces):
    if reader not in workspaces:
        workspaces[reader] = fuzzing.Workspace()
        fuzzing.prepare(reader, workspaces[reader])
    ws = workspaces[reader]
    target = fuzzing.TARGETS[reader]

    @settings(max_examples=EXAMPLES[reader], deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(damaged(reader))
    def check(data: bytes) -> None:
        result, exc = fuzzing.run_one(target, ws, data)
        assert result != fuzzing.UNEXPECTED, f"{type(exc).__name__}: {exc}"

    check()


def test_the_seeds_themselves_load_or_are_refused(workspaces):
    # the real files load: a target that refused everything would prove nothing
    for reader in fuzzing.TARGETS:
        ws = fuzzing.Workspace()
        fuzzing.prepare(reader, ws)
        try:
            results = [fuzzing.run_one(fuzzing.TARGETS[reader], ws, s)[0]
                       for s in fuzzing.seeds(reader)]
        finally:
            ws.close()
        assert fuzzing.UNEXPECTED not in results, reader
        assert fuzzing.OK in results, reader
