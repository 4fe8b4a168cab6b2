"""The motion gate's generators (drumtutor.gate.kits, drumtutor.gate.grooves): the same
kit and groove for the same seed, only kits and songs the project's own rules accept
(checked by ``drumtutor check`` on the written files too), and across 50 seeds every
variation of the kit and every stroke kind of the groove."""
from __future__ import annotations

import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest

from drumtutor.core.kit.files import kit_to_toml, save_kit
from drumtutor.core.song.files import save_song, song_to_toml
from drumtutor.core.song.model import SUPPORTED_METERS
from drumtutor.core.song.rules import song_violations
from drumtutor.gate import grooves, kits

ROOT = Path(__file__).resolve().parents[2]
SEEDS = range(50)


@cache
def kit_of(seed: int) -> kits.GateKit:
    return kits.generate_kit(seed)


@cache
def groove_of(seed: int) -> grooves.GateGroove:
    return grooves.generate_groove(seed, kit_of(seed).kit)


def test_the_same_seed_gives_the_same_kit_and_groove():
    for seed in (0, 17):
        a, b = kits.generate_kit(seed), kits.generate_kit(seed)
        assert kit_to_toml(a.kit) == kit_to_toml(b.kit)
        ga = grooves.generate_groove(seed, a.kit)
        gb = grooves.generate_groove(seed, b.kit)
        assert song_to_toml(ga.song, a.kit) == song_to_toml(gb.song, b.kit)
    assert kit_to_toml(kit_of(1).kit) != kit_to_toml(kit_of(2).kit)
    assert song_to_toml(groove_of(1).song, kit_of(1).kit) != song_to_toml(
        groove_of(2).song, kit_of(2).kit)


def test_every_kit_and_groove_passes_the_projects_rules():
    for seed in SEEDS:
        g, gg = kit_of(seed), groove_of(seed)
        assert kits.problems(g.kit) == [], seed
        assert song_violations(g.kit, gg.song) == [], seed
        assert sum(len(b.notes) for b in gg.song.blocks) > 0
        assert grooves.TEMPO[0] <= gg.song.tempo <= grooves.TEMPO[1]
        assert 1 <= len(gg.song.blocks) <= 4
        assert all(b.length == gg.song.meter.bar_steps for b in gg.song.blocks)


def test_written_kits_and_songs_pass_drumtutor_check(tmp_path):
    paths = []
    for seed in (3, 8):  # 3 is a left-handed kit
        g, gg = kit_of(seed), groove_of(seed)
        kit_path = tmp_path / f"k{seed}.toml"
        song_path = tmp_path / f"s{seed}.toml"
        save_kit(g.kit, kit_path, source_dir=kits.default_kit().sounds_dir)
        save_song(gg.song, song_path, g.kit)
        paths += [str(kit_path), str(song_path)]
    assert kit_of(3).lefty
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "check", *paths],
                       capture_output=True, text=True, timeout=120, cwd=ROOT, check=False)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.count(": ok: ") == 4
    # The sounds came along: the only warnings are the seating's, where a generated kit
    # puts a leg in a drum (the gate does not filter what the body hits).
    others = [w for w in r.stderr.splitlines() if "seated, the legs cannot clear" not in w]
    assert others == []


def test_the_kits_cover_what_real_kits_vary():
    gs = [kit_of(s) for s in SEEDS]
    snare = [g.snare_head_y for g in gs]
    throne = [g.throne_height for g in gs]
    hihat = [g.hihat_y for g in gs]
    assert min(snare) < 0.58 and max(snare) > 0.77
    assert all(0.549 <= y <= 0.801 for y in snare)
    assert min(throne) < 0.47 and max(throne) > 0.63
    assert max(g.throne_z for g in gs) - min(g.throne_z for g in gs) > 0.15
    # The hi-hat's stand gives 0.73..1.03 m of the asked 0.70..1.05.
    assert min(hihat) < 0.76 and max(hihat) > 1.0
    assert {g.ride for g in gs} == set(kits.RIDE_PLACES)
    layouts = {g.crashes for g in gs}
    assert {("left",), ("right",), ("left", "right")} <= layouts
    assert any(len(c) == 2 and c[0] == c[1] for c in layouts)
    assert {g.rack_toms for g in gs} == {1, 2, 3}
    assert {g.floor_toms for g in gs} == {1, 2}
    assert {g.lefty for g in gs} == {True, False}
    assert {"splash", "china", "cowbell"} <= {e for g in gs for e in g.extras}
    # what was drawn is in the kit
    for g in gs:
        roles = [p.role for p in g.kit.parts()]
        assert roles.count("crash") == len(g.crashes)
        assert roles.count("rack-tom") == g.rack_toms
        assert roles.count("floor-tom") == g.floor_toms
        kick = next(r for r in g.kit.hitpoints() if r.part.role == "kick")
        assert kick.hitpoint.kind == ("left-foot" if g.lefty else "right-foot")


def test_the_grooves_cover_every_stroke_kind_and_meter():
    kinds = set().union(*(groove_of(s).kinds for s in SEEDS))
    assert kinds == set(grooves.KINDS)
    meters = {(groove_of(s).song.meter.numerator, groove_of(s).song.meter.denominator)
              for s in SEEDS}
    assert meters == set(SUPPORTED_METERS)
    tempos = [groove_of(s).song.tempo for s in SEEDS]
    assert min(tempos) < 60 and max(tempos) > 180


@pytest.mark.parametrize("seed", [5, 11])
def test_refused_notes_are_counted_with_their_reason(seed):
    g = groove_of(seed)
    assert g.filtered == sum(g.reasons.values())
    assert str(g.filtered) in g.describe()
