"""``aemrs rooms list | show | validate | generate``."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import click
import numpy as np

from aemrs import _core
from aemrs.cli.errors import Group, user_error
from aemrs.cli.options import SEED
from aemrs.cli.targets import check_out_file
from aemrs.runs.files import atomic_write_text
from aemrs.sim.generate import DEFAULT_DESIGN, DESIGNS, SLOTS, GeneratedRoom, generate_room
from aemrs.sim.model import DEFAULT_FITNESS, FITNESS_RULES
from aemrs.sim.rooms import (
    ROOM_SETS,
    default_test_rooms,
    load_room,
)

__all__ = ["rooms_group"]

STEPS = 1000
"""The episode length the centre reading's Z_max is shown for (a run's default)."""
OTHER_FITNESS = next(f for f in FITNESS_RULES if f != DEFAULT_FITNESS)
"""The reading shown beside the default one."""


def _z_max(room: _core.Room) -> tuple[int, int]:
    """Z_max under the default reading (episodes of ``STEPS`` steps), then the other one."""
    return room.max_zones_for(DEFAULT_FITNESS, STEPS), room.max_zones_for(OTHER_FITNESS, STEPS)


def _reading(room: _core.Room, fitness: str) -> str:
    """``N under READING (what N counts)``."""
    n = room.max_zones_for(fitness, STEPS)
    if fitness == "centre":
        what = f"{STEPS} steps: min(steps + 1, {room.centre_zones} zones a centre can reach)"
    else:
        what = "zones the body can reach"
    return f"{n} under {fitness} ({what})"


def _z_max_text(room: _core.Room) -> str:
    """Z_max under the default reading, then the other one: what ``show`` and ``validate`` say."""
    return (
        f"Z_max {_reading(room, DEFAULT_FITNESS)}, the default reading; "
        f"{_reading(room, OTHER_FITNESS)}"
    )


@click.group("rooms", cls=Group)
def rooms_group() -> None:
    """List, show, validate and generate rooms."""


@rooms_group.command("list")
@click.option("--set", "room_sets", type=click.Choice(ROOM_SETS), multiple=True,
              help="Only this bundled set (repeatable) [default: every set].")  # fmt: skip
def rooms_list(room_sets: tuple[str, ...]) -> None:
    """List the bundled rooms, set by set (SET:N names a room wherever a room is taken).

    Z_max under a run's default reading (1000 steps) first, the other reading's beside it.
    """
    specs = [s for rs in room_sets or ROOM_SETS for s in default_test_rooms(rs)]
    with ThreadPoolExecutor(os.cpu_count()) as pool:  # preparing a room releases the GIL
        rooms = list(pool.map(load_room, specs))
    width = max(len(r.name) for r in rooms)
    key = max(len(s) for s in specs)
    first, other = f"Z_max {DEFAULT_FITNESS}", f"Z_max {OTHER_FITNESS}"
    click.echo(
        f"{'room':<{key}} {'name':<{width}}  walls  obstacles  {first}  {other}  centre zones"
    )
    for n, r in zip(specs, rooms, strict=True):
        walls = len(r.walls) - 4
        z_first, z_other = _z_max(r)
        click.echo(
            f"{n:<{key}} {r.name:<{width}}  {walls:>5}  {len(r.obstacles):>9}"
            f"  {z_first:>{len(first)}}  {z_other:>{len(other)}}  {r.centre_zones:>12}"
        )


@rooms_group.command("show")
@click.argument("room", metavar="N|SET:N|FILE")
@click.option("--toml", "as_toml", is_flag=True, help="Print the room as TOML.")
def rooms_show(room: str, as_toml: bool) -> None:
    """Show a room's summary and its zone map (# unreachable, . reachable, default reading)."""
    r = load_room(room)
    if as_toml:
        click.echo(r.to_toml(), nl=False)
        return
    x, y, heading = r.start
    click.echo(f"{r.name}  ({r.source})")
    click.echo(f"size {r.size:g} mm, {r.zones}x{r.zones} zones")
    click.echo(_z_max_text(r))
    click.echo(f"{len(r.walls) - 4} inner walls, {len(r.obstacles)} obstacles")
    click.echo(f"start x={x:g} y={y:g} heading={np.degrees(heading):g} deg")
    click.echo(f"zone map under {DEFAULT_FITNESS}:")
    grid = r.zone_map(DEFAULT_FITNESS)
    for row in grid[::-1]:
        click.echo("".join("#" if v < 0 else "." for v in row))


@rooms_group.command("validate")
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.pass_context
def rooms_validate(ctx: click.Context, files: tuple[str, ...]) -> None:
    """Check room TOML files; exit status 2 if any is invalid."""
    bad = 0
    for f in files:
        try:
            r = _core.Room.load(f)
        except (_core.AemrsError, OSError) as exc:
            bad += 1
            click.echo(f"Error: {user_error(exc).message}", err=True)
        else:
            click.echo(f"ok: {f}: {r.name}, {_z_max_text(r)}")
    if bad:
        ctx.exit(2)


def _generated_text(g: GeneratedRoom) -> list[str]:
    """What ``generate`` says of its room: the draw, the key, the features, Z_max."""
    f = g.features
    return [
        f"{g.room.name} (draw {g.attempt}): key {g.key}",
        f"{f['walls']:.0f} inner walls ({f['wall_length_mm']:.1f} mm), {f['pillars']:.0f} "
        f"obstacles, free area {f['free_area_m2']:.3f} m2, narrowest passage "
        f"{f['narrowest_passage_mm']:.1f} mm",
        _z_max_text(g.room),
    ]


@rooms_group.command("generate")
@click.option("--slot", type=click.IntRange(1, SLOTS), required=True,
              help="The room slot (room 1 the simplest).")  # fmt: skip
@click.option("--seed", type=SEED, required=True, help="The draw's seed.")
@click.option("--design", type=click.Choice(tuple(DESIGNS)), default=DEFAULT_DESIGN,
              show_default=True, help="The room design (docs/rooms.md).")  # fmt: skip
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the room file here (atomically) [default: print it].")  # fmt: skip
def rooms_generate(slot: int, seed: int, design: str, out: Path | None) -> None:
    """Draw a room of a design's slot with a seed: its TOML on stdout (or --out FILE).

    The same design, slot and seed give the same room (and content key) on any machine.
    The room's key, features and Z_max go to stderr.
    """
    check_out_file(out, "--out")
    g = generate_room(design, slot, seed)
    if out is None:
        click.echo(g.toml, nl=False)
    else:
        out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out, g.toml)
    for line in _generated_text(g):
        click.echo(line, err=True)
    if out is not None:
        click.echo(f"wrote {out}", err=True)
