"""``docs/study-file.md`` is generated from the schema, so the reference cannot go stale.

Regenerate with ``python -m slitflow.study.docs > docs/study-file.md``; a test fails when the
file differs from what the schema says.
"""

from __future__ import annotations

from slitflow.study.schema import FIELDS, SECTIONS

INTRO = """# The study file

A study file is TOML. It is resolved in layers: the defaults below (which reproduce Table 1 of
Marchelli, Leonardi & Pirulli), then a preset (`--preset NAME`, or `preset = "NAME"` at the top
of the file), then the file itself. Every field is optional. Unknown sections or fields are
errors (they are usually typos). `slitflow prepare --show [STUDY.toml | --preset NAME]` prints
the fully resolved study as a valid study file to start from.

```toml
preset = "demo"          # optional base

[sweep]
slopes = [30.0, 40.0]    # deg
slit_over_r = [3.0, 5.0] # S / r; or slit_width = [0.15, 0.25] in metres
rolling = ["cdt", "epsd"]
replicates = 3

[run]
end_time = 20.0          # s
```

The sweep is the Cartesian product of `slopes` x outlet widths x `model` x `rolling` x
replicates; a closed-barrier case per slope and contact setting is added unless
`closed_reference = false`. Case ids read `theta30_Sr5`, `theta30_closed`, with `_epsd`,
`_hertz`, `_rep2` appended where that field is swept. With `free_field = true` each distinct
flow (the cases that differ only in the barrier) also gets a barrier-less companion,
`theta30_free` (`barrier.kind = "none"`), for the impact coefficients of the undisturbed flow
(`docs/metrics.md`, "Free field").

Any other scalar field can be swept too, by its dotted name in `[sweep.fields]`:

```toml
[sweep]
slopes = [40.0]
slit_over_r = [5.0]
combine = "product"      # or "zip": the i-th values together, all lists of one length

[sweep.fields]
"contact.friction" = [0.4, 0.577, 0.7]
"particles.density" = [2000.0, 2650.0]
```

Each value is checked exactly as if it were written in its own section (type and range), and
every point of the sweep must pass the consistency checks below. Not sweepable: list-valued
fields, the fields of `[study]` and `[sweep]`, and `contact.model`, `contact.rolling`,
`particles.seed` (swept by `sweep.model`, `sweep.rolling`, `sweep.seeds`). The axes of
`[sweep.fields]` combine with each other as a product (default) or zipped; their points then
multiply the classic product (slopes x outlet widths x model x rolling x replicates), and each
point gets its own closed reference. The case ids gain one part per swept field, the field's key
and its value in the shortest exact form: `theta40_Sr5_friction0.4_density2000`,
`theta40_closed_friction0.4_density2000` (a word or boolean after a dash: `packing-settled`;
where the key is ambiguous, `section_key`: `barrier_slit_count3`). `study.json` lists the axes
(`axes`: name, field, values) and each case's values (`axes` of the case), so
`slitflow run --filter friction=0.4` selects by them, and `slitflow report` has one
`metrics.csv` column per swept field (named by the dotted field), a replicate group per point
and one figure per field (`docs/metrics.md`).

Validation checks each field's type and range (below) and then the consistency of the whole:
the block inside the domain and upstream of the barrier, the slits narrower than the channel
and not overlapping, the grains fitting the block at a physical packing fraction (at most
pi/6, the cubic lattice slitflow builds), a user timestep below the stable limit (a tenth of
the shortest contact), the output intervals no longer than the run. Every problem is reported
on its own line naming the field, the value and what is allowed; the exit code is 2 and nothing
is written.

Ranges: `(a, b)` excludes, `[a, b]` includes the bound.
"""


def study_file_markdown() -> str:
    out = [INTRO]
    for section in SECTIONS:
        out.append(f"\n## [{section}]\n")
        out.append("| field | unit | default | allowed | meaning |")
        out.append("|---|---|---|---|---|")
        for f in FIELDS:
            if f.section != section:
                continue
            default = "(not set)" if f.default is None else (
                str(f.default).lower() if isinstance(f.default, bool) else repr(f.default)
                if isinstance(f.default, str) else
                f"{f.default:.6g}" if isinstance(f.default, float) else str(f.default))
            allowed = {"name": "letters, digits, _ . -",
                       "table": "scalar fields, each a list of values"}.get(f.kind) \
                or f.range_text()
            out.append(f"| `{f.key}` | {f.unit} | `{default}` | {allowed} | {f.doc} |")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(study_file_markdown(), end="")
