"""CF-1.8 form of the campaign datasets: the types it allows, and a check of a written file.

CF-1.8 (section 2.2) allows the classic netCDF numeric types (byte, short, int, float,
double), char, and since 1.8 the netCDF-4 variable-length ``string``; 64-bit and unsigned
integers came only with CF-1.9. Every dataset this project writes passes
:func:`conform` on the way out (``analysis.datasets.summary.write_netcdf``), and the test suite
runs :func:`problems` on every file a campaign produced.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

CONVENTIONS = "CF-1.8"

# Global attributes every campaign dataset carries (provenance, see the developers' guide).
PROVENANCE_ATTRS = ("title", "source", "history", "campaign", "config_hash", "git_revision", "yade_version")

_INT32 = np.iinfo(np.int32)
_ALLOWED_NUMERIC = {np.dtype(t) for t in ("int8", "int16", "int32", "float32", "float64")}


def _check_range(name: str, values: np.ndarray) -> None:
    if values.size and (values.min() < _INT32.min or values.max() > _INT32.max):
        raise ValueError(f"variable {name!r} holds integers outside int32, which CF-1.8 cannot store")


def conform(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` ready to be written in CF-1.8's types.

    Booleans become bytes; wider integers are written as int32 (through their encoding,
    which also holds for index coordinates), refusing any out of range. String variables
    lose a ``units`` attribute (a name has no unit); ``Conventions`` is set to CF-1.8.
    Encodings ``ds`` kept from a file it was read from are dropped: the written file's
    layout is this function's and the writer's alone.
    """
    out = ds.copy()
    for variable in out.variables.values():
        variable.encoding = {}
    for name in list(out.data_vars):
        if out[name].dtype == bool:
            out[name] = out[name].astype(np.int8)
    for name, variable in out.variables.items():
        values = variable.values
        if values.dtype.kind in "iu" and values.dtype not in _ALLOWED_NUMERIC:
            _check_range(str(name), values)
            variable.encoding["dtype"] = "int32"
        if values.dtype.kind in "OSU":
            variable.attrs.pop("units", None)
        if "flag_values" in variable.attrs:
            written = np.dtype(variable.encoding.get("dtype", values.dtype))
            variable.attrs["flag_values"] = np.asarray(variable.attrs["flag_values"]).astype(written)
    out.attrs["Conventions"] = CONVENTIONS
    return out


def problems(path: str | Path) -> list[str]:
    """What in the netCDF file ``path`` breaks CF-1.8 or this project's provenance rules.

    Read with netCDF4 itself, so the types are those on disk, not as decoded. Checks:
    the ``Conventions`` and provenance global attributes, every variable's type among
    CF-1.8's, a ``long_name`` on every variable, ``units`` on every numeric one and none
    on a string, ``flag_values`` of the variable's own type.
    """
    import netCDF4

    found = []
    with netCDF4.Dataset(path) as nc:
        if nc.data_model != "NETCDF4":
            found.append(f"data model {nc.data_model}, expected NETCDF4")
        attrs = set(nc.ncattrs())
        if "Conventions" not in attrs or nc.getncattr("Conventions") != CONVENTIONS:
            found.append(f"Conventions is not {CONVENTIONS}")
        found += [f"global attribute {a!r} missing" for a in PROVENANCE_ATTRS if a not in attrs]
        for name, variable in nc.variables.items():
            names = set(variable.ncattrs())
            is_string = variable.dtype is str or np.dtype(variable.dtype).kind == "S"
            if not is_string and np.dtype(variable.dtype) not in _ALLOWED_NUMERIC:
                found.append(f"{name}: type {variable.dtype} is not a CF-1.8 type")
            if "long_name" not in names:
                found.append(f"{name}: no long_name")
            if is_string and "units" in names:
                found.append(f"{name}: a string variable with units")
            if not is_string and "units" not in names:
                found.append(f"{name}: no units")
            if "flag_values" in names:
                flags = np.asarray(variable.getncattr("flag_values"))
                if flags.dtype != np.dtype(variable.dtype):
                    found.append(f"{name}: flag_values of type {flags.dtype}, variable {variable.dtype}")
    return found


# Where the IOOS checker's own code fails on a valid file (string coordinates, such as the
# set names, have no difference to test for monotonicity): its error, not the file's.
CHECKER_OWN_ERRORS = frozenset({"check_coordinate_variables_strict_monotonicity"})


def checker_failures(path: str | Path, standard: str = "cf:1.8") -> list[str]:
    """What the IOOS compliance checker finds against ``standard`` in the netCDF file ``path``.

    Its failed checks of high and medium priority (errors and warnings; suggestions left
    out), each as ``section: message``, and any check that raised except those in
    :data:`CHECKER_OWN_ERRORS`. The checker (``compliance-checker``) is a development
    dependency: the test suite holds every dataset a campaign writes to it.
    """
    from compliance_checker.runner import CheckSuite

    suite = CheckSuite()
    suite.load_all_available_checkers()
    # Closed here, not left to the garbage collector: a netCDF4 handle finalised in the middle
    # of another HDF5 call (xarray opening a file) crashes the process.
    dataset = suite.load_dataset(str(path))
    try:
        groups, raised = suite.run_all(dataset, [standard], skip_checks=[])[standard]
    finally:
        dataset.close()
    found = [
        f"{name}: the checker raised {error[0]!r}"
        for name, error in raised.items()
        if name not in CHECKER_OWN_ERRORS
    ]
    for group in groups:
        scored, possible = group.value if isinstance(group.value, tuple) else (int(bool(group.value)), 1)
        if scored < possible and group.weight >= 2:
            found += [f"{group.name}: {message}" for message in group.msgs]
    return found
