"""FMI 2.0 FMUs of the free-input model (Model Exchange and Co-Simulation), of the thesis chair or of
any chair: `build_fmu`.

Data flow: the free-input model's CasADi Functions (`castor_casadi.model`: ``model("free")`` for the
thesis chair on the legacy p, ``chair_model(structure, "free")`` for a chair on its p layout; rhs,
outputs, the projection of Appendix F.E) -> C by `castor_casadi.compiled.backend.c_source` (the generator and
options of generated/ and ``codegen --chair``) -> sources/castor_fmu_model.c; the variables read off the
model's layouts (`spec`, `variables`) -> sources/castor_fmu_layout.h and modelDescription.xml; the FMI
wrapper sources/castor_fmi2.c (one fixed file of this package for every chair). The shared library
binaries/linux64/<identifier>.so is compiled from these sources with the system compiler.

The thesis chair's FMU is castor_wheelchair.fmu; a chair's is castor_<name>.fmu (castor_four_wheel.fmu).
Variables (value references in this order):
    states      x = (q, qd) of the model's layouts (castor_casadi.implicit.names); the body's coordinates
                and every castor's swivel angle are outputs
    derivatives der(<state>)
    inputs      u = (F_P, M_P)
    outputs     the contact forces and rolling resistances (N): F_n, F_t, F_long, F_rear_lateral, F_l
                (thesis chair), per castor NAME.F_n, NAME.F_t, NAME.F_long, NAME.F_l, in springs mode per
                fixed wheel NAME.F_n, and F_rear_lateral (a chair)
    parameters  every entry of the model's p but F_P, M_P (a chair's as NAME.PARAM), start = the design,
                and the Co-Simulation step `integrator_step`
Modules: `spec` (what an FMU exports), `variables` (the variable list), `sources` (the C),
`description` (modelDescription.xml); this module builds the .fmu. Docs: docs/fmu.md.
"""
from __future__ import annotations

import subprocess
import tempfile
import zipfile
from io import BytesIO
from pathlib import Path

from .. import io
from ..compiled.backend import compiler
from .description import model_description
from .sources import MODEL_BASENAME, WRAPPER, sources
from .spec import THESIS_IDENTIFIER, fmu_spec
from .variables import variables

#: the thesis chair's FMU; a chair's is castor_<name>.fmu
FMU_NAME = f"{THESIS_IDENTIFIER}.fmu"
#: how binaries/linux64/castor_wheelchair.so is compiled (all sources in one command)
COMPILE_FLAGS = ["-O2", "-fPIC", "-shared", "-std=c99"]
__all__ = ["build_fmu", "fmu_spec", "variables", "sources", "model_description", "FMU_NAME"]


def build_fmu(out_dir="castor_out", design=None) -> Path:
    """Write the FMU of a design into out_dir (whole or not at all, `castor_casadi.io`) and return its
    path: ``design`` None or `Parameters` the thesis chair's castor_wheelchair.fmu (start values the
    design's, default Table II); a `Chair`, a built-in chair name or a chair file that chair's
    castor_<name>.fmu. Needs a C compiler ($CC, gcc or cc); raises RuntimeError with the compiler's
    message when it fails."""
    cc = compiler()
    if cc is None:
        raise RuntimeError("building the FMU needs a C compiler: set CC or install gcc")
    io.check_folder(out_dir)
    s = fmu_spec(design)
    vars_ = variables(s)
    guid, files = sources(s, vars_)
    with tempfile.TemporaryDirectory(prefix="castor_fmu_") as tmp:
        tmp = Path(tmp)
        for name, text in files.items():
            (tmp / name).write_text(text)
        so = tmp / f"{s.identifier}.so"
        cmd = [*cc, *COMPILE_FLAGS, WRAPPER, f"{MODEL_BASENAME}.c", "-o", so.name, "-lm"]
        try:                                          # relative names: no temporary path in the binary
            subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=tmp)
        except (OSError, subprocess.CalledProcessError) as exc:
            detail = getattr(exc, "stderr", None) or str(exc)
            raise RuntimeError(f"compiling the FMU failed: {' '.join(detail.split())[:400]}") from None
        entries = {"modelDescription.xml": model_description(s, vars_, guid).encode(),
                   f"binaries/linux64/{s.identifier}.so": so.read_bytes(),
                   **{f"sources/{name}": text.encode() for name, text in sorted(files.items())}}
    buffer = BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in entries.items():           # fixed time stamps: the same sources, the same zip
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
            z.writestr(info, data)
    return Path(io.write_bytes(Path(out_dir) / f"{s.identifier}.fmu", buffer.getvalue()))
