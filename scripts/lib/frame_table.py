"""Markdown rows of a run's frames from its run.json, for the shot tables of docs/renders.md:
    python3 scripts/lib/frame_table.py RUN IMAGE_PREFIX K [K ...]
One row per frame index K: time, particles, largest density error, steps, volume per particle
against frame 0, largest speed, wall seconds since the start, and the image
docs/img/IMAGE_PREFIX_tTIME.png."""
import json
import sys


def rows(run, prefix, indices):
    frames = json.load(open(f"{run}/run.json"))["frames"]
    by_index = {f["index"]: f for f in frames}
    first = by_index[0]
    v0 = first["total_volume"] / first["particles"]
    out = [
        "| frame time | particles | ρ err | steps | ΔV (per particle) | max speed (m/s) | wall s | image |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for k in indices:
        f = by_index[k]
        dv = f["total_volume"] / f["particles"] / v0 - 1.0
        t = f"{f['time']:g}"
        out.append(
            f"| {t} s | {f['particles']} | {f['max_density_error']:.3f} | {f['steps']} "
            f"| {100 * dv:+.2f} % | {f['max_speed']:.3f} | {f['wall_s']:.0f} "
            f"| ![t = {t} s](img/{prefix}_t{t}.png) |"
        )
    # The docs' minus sign.
    return [row.replace("| -", "| −") for row in out]


if __name__ == "__main__":
    run, prefix, *ks = sys.argv[1:]
    print("\n".join(rows(run, prefix, [int(k) for k in ks])))
