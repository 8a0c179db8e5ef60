"""`check --suggest`: the changed designs that pass, as ready spec files carrying the envelope."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from ..io.spec import Spec
from ..io.spec_files import design_to_dict, dump_spec
from ..io.writers import text_writer, write_outputs
from ..io.paths import output_stems

if TYPE_CHECKING:
    from ..analyses.check import CheckReport

FIELDS = ("k", "lambda", "theta_bar")


def suggestions(items, reports: list[CheckReport], out_dir: str | Path | None) -> list[CheckReport]:
    """Each failing report with its suggestions; written as `DIR/<spec>_<field>.toml` when ``out_dir`` is given."""
    from ..analyses.suggest import suggest

    stems = output_stems([item.source if isinstance(item, Spec) else None for item in items])
    files, out = {}, []
    for item, report, stem in zip(items, reports, stems):
        if report.passed:
            out.append(report)
            continue
        design = item.to_design() if isinstance(item, Spec) else item
        found = suggest(design, report.envelope)
        entries: dict = {}
        for field in FIELDS:
            sug = found.get(field)
            if sug is None:
                entries[field] = None
                continue
            entry = {"value": sug.value, "passes": sug.result.passed, "spec": None}
            if out_dir is not None:
                target = Path(out_dir) / f"{stem}_{field}.toml"
                name = f"{report.source.title} ({field} = {sug.value:.6g})"
                data = design_to_dict(sug.design, name, item if isinstance(item, Spec) else None)
                env = report.envelope.as_dict()
                data["operating"] = {key: env[key] for key in ("omega_min", "omega_max", "theta_min", "theta_max")}
                files[target] = text_writer(dump_spec(data, ".toml"))
                entry["spec"] = str(target)
            entries[field] = entry
        out.append(replace(report, suggestions=entries))
    if files:
        write_outputs(files)
    return out
