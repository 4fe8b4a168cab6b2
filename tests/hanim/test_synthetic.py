"""The synthetic full-LOA humanoid: the reader on the 70-90+ joint case."""
from __future__ import annotations

from drumtutor.core.hanim import load_humanoid
from drumtutor.core.hanim.synthetic import SPINE, write_full_humanoid


def test_full_humanoid_loads(tmp_path) -> None:
    h = load_humanoid(write_full_humanoid(tmp_path))
    assert len(h.joints) == 94
    assert len({j.name for j in h.joints}) == 94
    assert len(h.segments) == 94 and h.triangle_count == 94 * 12
    assert h.warnings == []
    # the whole spine is one chain from vl5 to vc1, then the skull
    chain = [j.name for j in reversed(h.joint("skullbase").path_to_root())]
    assert chain == ["HumanoidRoot", *SPINE, "skullbase"]
    assert h.joint("l_pinky3").parent.name == "l_pinky2"
    assert h.joint("r_thumb1").parent.name == "r_wrist"
    assert h.joint("l_metatarsal").parent.name == "l_midtarsal"
    assert all(len(j.llimit) == 3 for j in h.joints if j.name != "HumanoidRoot")
