"""Verification figures (matplotlib, Agg backend), written atomically as PNG."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from slitflow.atomic import atomic_write  # noqa: E402


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=120, bbox_inches="tight", format="png"),
                 suffix=".png")
    plt.close(fig)
    return path


def force_overlap(curves, path: Path) -> Path:
    """Force against overlap of the elastic impacts, with Hertz' F = 4/3 Y* sqrt(R*) d^1.5."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for c in curves:
        d_l, f_l = c["liggghts"]
        d_k, f_k = c["kernel"]
        m = d_l > 0
        line, = ax.plot(d_l[m] * 1e6, f_l[m], lw=2, label=f"{c['label']} LIGGGHTS")
        mk = d_k > 0
        ax.plot(d_k[mk] * 1e6, f_k[mk], "--", color="k", lw=0.8)
        d = np.linspace(0, d_l.max(), 100)
        ax.plot(d * 1e6, 4 / 3 * c["y_eff"] * np.sqrt(c["r_eff"]) * d**1.5, ":",
                color=line.get_color(), lw=2)
    ax.set_xlabel("overlap [um]")
    ax.set_ylabel("normal force [N]")
    ax.set_yscale("log")
    ax.set_xscale("log")
    ax.set_title("Elastic impacts: LIGGGHTS (solid), kernel (dashed), Hertz (dotted)")
    ax.legend(fontsize=7)
    return _save(fig, path)


def restitution(points, path: Path) -> Path:
    """Output against input restitution for each normal law, with the theory lines."""
    fig, ax = plt.subplots(figsize=(5.5, 5))
    ax.plot([0, 1], [0, 1], color="0.8", lw=1, label="e_out = e_in")
    for variant in sorted({p["variant"] for p in points}):
        ps = sorted((p for p in points if p["variant"] == variant), key=lambda p: p["e_in"])
        e_in = [p["e_in"] for p in ps]
        line, = ax.plot(e_in, [p["theory"] for p in ps], "-", lw=1, label=f"{variant} theory")
        ax.plot(e_in, [p["liggghts"] for p in ps], "o", color=line.get_color(), mfc="none",
                label=f"{variant} LIGGGHTS")
        ax.plot(e_in, [p["kernel"] for p in ps], "x", color=line.get_color(),
                label=f"{variant} kernel")
    ax.set_xlabel("input restitution e_in")
    ax.set_ylabel("measured restitution e_out")
    ax.legend(fontsize=7)
    return _save(fig, path)


def oblique(points, path: Path) -> Path:
    """Tangential restitution against incidence angle with the rigid-body lines."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ps = sorted(points, key=lambda p: p["angle"])
    if ps:
        crit = ps[0]["critical"]
        ang = np.linspace(1, 89, 200)
        mu_term = np.tan(np.radians(crit)) / 3.5
        et = np.where(np.tan(np.radians(ang)) > 3.5 * mu_term,
                      1 - mu_term / np.tan(np.radians(ang)), 5 / 7)
        ax.plot(ang, et, "-", color="0.4", label="rigid body (stick / slide)")
        ax.axvline(crit, color="0.8", ls=":", label=f"critical angle {crit:.1f} deg")
    ax.plot([p["angle"] for p in ps], [p["liggghts"] for p in ps], "o", mfc="none",
            label="LIGGGHTS")
    ax.plot([p["angle"] for p in ps], [p["kernel"] for p in ps], "x", label="kernel")
    ax.set_xlabel("incidence angle from the normal [deg]")
    ax.set_ylabel("tangential restitution v_t' / v_t")
    ax.legend(fontsize=8)
    return _save(fig, path)


def column(curves, path: Path) -> Path:
    """Static column: floor force over the weight, and kinetic energy over the input, vs time."""
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    for c in curves:
        style = "-" if "LIGGGHTS" in c["label"] else "--"
        ax1.plot(c["t"], c["force"], style, lw=1.2, label=c["label"])
        ax2.semilogy(c["t"], np.maximum(c["energy"], 1e-12), style, lw=1.2, label=c["label"])
    ax1.axhline(1.0, color="0.6", ls=":", lw=1)
    ax1.set_ylabel("floor force / (N m g)")
    ax2.set_ylabel("(kinetic + rotational) / E0")
    ax2.set_xlabel("time [s]")
    ax1.set_title("Static column: LIGGGHTS (solid), kernel (dashed)")
    ax1.legend(fontsize=7)
    return _save(fig, path)


def write_all(plots: dict, out: Path) -> list[Path]:
    out = Path(out)
    made = []
    if plots.get("force_overlap"):
        made.append(force_overlap(plots["force_overlap"], out / "force_overlap.png"))
    if plots.get("restitution"):
        made.append(restitution(plots["restitution"], out / "restitution.png"))
    if plots.get("oblique"):
        made.append(oblique(plots["oblique"], out / "oblique.png"))
    if plots.get("column"):
        made.append(column(plots["column"], out / "column.png"))
    return made
