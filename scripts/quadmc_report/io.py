"""Read a quadmc results file (HDF5, layout in schemas/results.md) into plain numpy arrays.

The reader refuses files that do not say they are quadmc results, and versions it does not know
(OpenMC's rule: a reader never guesses at a layout it was not written for).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import h5py
import numpy as np

FORMAT_NAME = "quadmc-results"
SUPPORTED_VERSIONS = (1, 2)  # 2: numerics_version, /runs/checksum (schemas/results.md)
TOGGLES = ("gyro", "centripetal", "drag", "wind", "rotor_inertia")
STATUS_OK = 0
STATUS_NOT_RUN = -1  # a row allocated but not (yet) flown: shard or interrupted files


def base_config(study: dict) -> dict:
    """The study's base configuration (the canonical study JSON holds it whole under `base`)."""
    base = study.get("base", {}) if isinstance(study, dict) else {}
    return base if isinstance(base, dict) else {}


def set_pointer(doc, pointer: str, value) -> bool:
    """Set the value at a JSON pointer (RFC 6901) in place; False (nothing changed) if its
    parent does not exist -- the canonical base config has every field, so that means a
    pointer this reader cannot place."""
    parts = [p.replace("~1", "/").replace("~0", "~") for p in pointer.split("/")[1:]]
    if not parts:
        return False
    node = doc
    for p in parts[:-1]:
        if isinstance(node, list) and p.isdigit() and int(p) < len(node):
            node = node[int(p)]
        elif isinstance(node, dict) and p in node:
            node = node[p]
        else:
            return False
    last = parts[-1]
    if isinstance(node, list) and last.isdigit() and int(last) < len(node):
        node[int(last)] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        return False
    return True


class FormatError(ValueError):
    """The file is not a quadmc results file this reader understands."""


def _text(value) -> str:
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray) and value.shape == ():
        return _text(value[()])
    if isinstance(value, np.generic):
        return _text(value.item())
    return str(value)


def _strings(dataset) -> List[str]:
    data = dataset[()]
    if np.ndim(data) == 0:
        return [_text(data)]
    return [_text(v) for v in data]


def _status_names(ds) -> Dict[int, str]:
    """Status code -> name, from an HDF5 enum type or a names attribute (index = code)."""
    enum = h5py.check_enum_dtype(ds.dtype)
    if enum:
        return {int(v): k for k, v in enum.items()}
    for key in ("names", "status_names", "enum"):
        if key in ds.attrs:
            raw = ds.attrs[key]
            if isinstance(raw, (str, bytes)):
                text = _text(raw)
                try:
                    parsed = json.loads(text)
                except json.JSONDecodeError:
                    parsed = [s.strip() for s in text.split(",")]
                if isinstance(parsed, dict):
                    return _names_from_mapping(parsed)
                return {i: str(n) for i, n in enumerate(parsed)}
            return {i: _text(n) for i, n in enumerate(np.atleast_1d(raw))}
    return {STATUS_OK: "ok"}


def _names_from_mapping(parsed: dict) -> Dict[int, str]:
    # Either {"ok": 0, ...} or {"0": "ok", ...}.
    out = {}
    for k, v in parsed.items():
        if isinstance(v, (int, float)):
            out[int(v)] = str(k)
        else:
            out[int(k)] = str(v)
    return out


@dataclass
class Results:
    """Everything the report needs from one results file, one entry per run unless noted."""

    path: str
    attrs: Dict[str, object]
    study: dict
    run_id: np.ndarray
    sample_id: np.ndarray
    variant_id: np.ndarray
    status: np.ndarray
    status_names: Dict[int, str]
    wall_time_s: np.ndarray
    message: List[str]
    variant_names: List[str]
    factors: Dict[str, np.ndarray]  # toggle -> 0/1 per run
    params: Dict[str, np.ndarray]  # parameter name -> sampled value per run
    param_pointers: Dict[str, str]
    metrics: Dict[str, np.ndarray]  # metric name -> float64 per run
    metric_units: Dict[str, str]
    metric_definitions: Dict[str, str] = field(default_factory=dict)
    param_describe: Dict[str, str] = field(default_factory=dict)
    reference_name: Optional[str] = None  # as the file states it (/runs attribute or flag)
    trajectories: Dict[int, Dict[str, Dict[str, np.ndarray]]] = field(default_factory=dict)
    trajectory_units: Dict[str, str] = field(default_factory=dict)
    # The design's unit-cube points, one row per sample id (every sample, run or not), columns
    # named by design_columns (the random parameters): only Morris files have them.
    design_points: Optional[np.ndarray] = None
    design_columns: List[str] = field(default_factory=list)

    @property
    def n_runs(self) -> int:
        return int(self.run_id.size)

    @property
    def n_variants(self) -> int:
        return len(self.variant_names)

    def variant_factors(self) -> List[Dict[str, int]]:
        """Factor values of each variant, from the per-run /factors rows (the ground truth)."""
        out = []
        for v in range(self.n_variants):
            rows = np.flatnonzero(self.variant_id == v)
            values = {}
            for t in TOGGLES:
                if t in self.factors and rows.size:
                    values[t] = int(self.factors[t][rows[0]])
                else:
                    values[t] = 0
            out.append(values)
        return out

    def choices(self, name: str) -> Optional[list]:
        """The listed values of a `choice` or `grid` parameter, from the study as run (the
        canonical study lists a grid's points); None for a distribution."""
        for spec in self.study.get("parameters", []) if isinstance(self.study, dict) else []:
            if not isinstance(spec, dict) or spec.get("name") != name:
                continue
            if isinstance(spec.get("choice"), dict):
                return list(spec["choice"].get("values", []))
            if isinstance(spec.get("grid"), list):
                return list(spec["grid"])
        return None

    def resolved_param(self, name: str) -> list:
        """Per-run value of a parameter as the flight used it: a choice's stored number is
        the chosen value itself when the choices are numbers and it is one of them, else the
        index of the choice (docs/studies.md)."""
        raw = self.params[name]
        values = self.choices(name)
        if not values:
            return raw.tolist()
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
        if numeric and set(np.unique(raw).tolist()) <= {float(v) for v in values}:
            return raw.tolist()
        return [values[int(v)] if 0 <= int(v) < len(values) else None for v in raw]

    def sample_config(self, sample: int) -> dict:
        """The base configuration patched with this sample's parameter values, as the engine
        builds it (docs/studies.md: a sample patches the base JSON at each pointer)."""
        import copy
        config = copy.deepcopy(base_config(self.study))
        rows = np.flatnonzero(self.sample_id == sample)
        if rows.size:
            for name, pointer in self.param_pointers.items():
                if pointer.startswith("/"):
                    value = self.resolved_param(name)[rows[0]]
                    set_pointer(config, pointer, value)
        return config

    def status_name(self, code: int) -> str:
        return self.status_names.get(int(code), f"status {int(code)}")

    def reference_variant(self) -> Optional[int]:
        """Index of the variant the difference metrics (e_rotor*, int_sq_*) are measured against."""
        if self.reference_name in self.variant_names:
            return self.variant_names.index(self.reference_name)
        factors_spec = self.study.get("factors", {}) if isinstance(self.study, dict) else {}
        ref = factors_spec.get("reference") if isinstance(factors_spec, dict) else None
        if isinstance(ref, str) and ref in self.variant_names:
            return self.variant_names.index(ref)
        if isinstance(ref, dict):
            for v, f in enumerate(self.variant_factors()):
                if all(int(bool(ref.get(t, False))) == f[t] for t in TOGGLES):
                    return v
        # Default of the study format: all factors off (the paper's simplified model).
        for v, f in enumerate(self.variant_factors()):
            if not any(f.values()):
                return v
        return None


def _read_variants(runs, variant_id: np.ndarray):
    """(names, reference name or None) from /runs/variants (compound rows: name, one flag per
    toggle, reference flag) and the /runs reference_variant attribute."""
    n = int(variant_id.max()) + 1 if variant_id.size else 0
    names = [f"variant_{i}" for i in range(n)]
    ref = _text(runs.attrs["reference_variant"]) if "reference_variant" in runs.attrs else None
    obj = runs.get("variants")
    if isinstance(obj, h5py.Group):
        for key in ("name", "names"):
            if key in obj:
                names = _strings(obj[key])
    elif isinstance(obj, h5py.Dataset) and obj.dtype.names:
        rows = obj[()]
        key = "name" if "name" in obj.dtype.names else obj.dtype.names[0]
        names = [_text(v) for v in rows[key]]
        if ref is None and "reference" in obj.dtype.names:
            flagged = [names[i] for i, f in enumerate(rows["reference"]) if f]
            ref = flagged[0] if flagged else None
    elif isinstance(obj, h5py.Dataset):
        names = _strings(obj)
    return names, ref


def _read_trajectories(f, out: Results) -> None:
    if "trajectories" not in f:
        return
    for sample_key, sample_group in f["trajectories"].items():
        if not sample_key.startswith("sample_"):
            continue
        k = int(sample_key[len("sample_") :])
        per_variant = {}
        for variant, group in sample_group.items():
            if not isinstance(group, h5py.Group):
                continue
            signals = {}
            for name, ds in group.items():
                if isinstance(ds, h5py.Dataset):
                    signals[name] = np.asarray(ds[()], dtype=float)
                    if "units" in ds.attrs and name not in out.trajectory_units:
                        out.trajectory_units[name] = _text(ds.attrs["units"])
            per_variant[variant] = signals
        out.trajectories[k] = per_variant


def check_format(attrs) -> int:
    """Return the format version, or raise FormatError saying what is wrong."""
    fmt = _text(attrs["format"]) if "format" in attrs else None
    if fmt != FORMAT_NAME:
        raise FormatError(f"not a quadmc results file: root attribute 'format' is {fmt!r}, "
                          f"expected {FORMAT_NAME!r}")
    if "format_version" not in attrs:
        raise FormatError("quadmc results file without a 'format_version' root attribute")
    version = int(np.asarray(attrs["format_version"]).item())
    if version not in SUPPORTED_VERSIONS:
        raise FormatError(f"unsupported results format_version {version}: this report reads "
                          f"version(s) {', '.join(map(str, SUPPORTED_VERSIONS))}; "
                          "update scripts/quadmc_report or rerun the study with a matching engine")
    return version


def _open(path: str):
    """h5py.File, or FormatError in one line when the file is not HDF5 at all."""
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        raise FormatError(f"not a quadmc results file: not readable as HDF5 ({exc})") from None


def load(path: str, with_trajectories: bool = True) -> Results:
    """Read a results file; FormatError (one line) for anything that is not one."""
    with _open(path) as f:
        check_format(f.attrs)
        try:
            return _load(f, path, with_trajectories)
        except KeyError as exc:
            raise FormatError(f"quadmc results file without a required object: {exc}") from None


def _in_file_order(f, group: str, values: dict) -> dict:
    """Reorder by the group's `names` attribute (the study's order), when it has one."""
    if group not in f or "names" not in f[group].attrs:
        return values
    order = [n for n in _strings_attr(f[group].attrs["names"]) if n in values]
    return {n: values[n] for n in order + [n for n in values if n not in order]}


def _strings_attr(raw) -> List[str]:
    return [_text(v) for v in np.atleast_1d(raw)]


def _load(f, path: str, with_trajectories: bool) -> Results:
    attrs = {k: (_text(v) if isinstance(v, (bytes, str, np.bytes_)) else
                 np.asarray(v).item() if np.asarray(v).size == 1 else np.asarray(v))
             for k, v in f.attrs.items()}
    try:
        study = json.loads(str(attrs.get("study_json", "{}")))
    except json.JSONDecodeError as exc:
        raise FormatError(f"root attribute study_json is not valid JSON: {exc}") from exc
    runs = f["runs"]
    run_id = np.asarray(runs["run_id"][()], dtype=np.int64)
    n = run_id.size
    status_ds = runs["status"]
    status = np.asarray(status_ds[()]).astype(np.int64)
    done = np.ones(n, dtype=bool)
    if "done" in runs:  # a run never flown (interrupted file) is not a failure: drop it
        done = np.asarray(runs["done"][()]).astype(bool)
    done &= status != STATUS_NOT_RUN
    sample_id = np.asarray(runs["sample_id"][()], dtype=np.int64)
    variant_id = np.asarray(runs["variant_id"][()], dtype=np.int64)
    wall = (np.asarray(runs["wall_time_s"][()], dtype=float) if "wall_time_s" in runs
            else np.full(n, np.nan))
    message = _strings(runs["message"]) if "message" in runs else [""] * n
    variant_names, reference_name = _read_variants(runs, variant_id)
    factors = {}
    if "factors" in f:
        for t, ds in f["factors"].items():
            factors[t] = np.asarray(ds[()]).astype(np.int64)
    params, pointers, describe = {}, {}, {}
    if "params" in f:
        for name, ds in f["params"].items():
            params[name] = np.asarray(ds[()], dtype=float)
            pointers[name] = _text(ds.attrs["pointer"]) if "pointer" in ds.attrs else ""
            describe[name] = _text(ds.attrs["describe"]) if "describe" in ds.attrs else ""
    metrics, units, definitions = {}, {}, {}
    if "metrics" in f:
        for name, ds in f["metrics"].items():
            metrics[name] = np.asarray(ds[()], dtype=float)
            units[name] = _text(ds.attrs["units"]) if "units" in ds.attrs else ""
            if "definition" in ds.attrs:
                definitions[name] = _text(ds.attrs["definition"])
    metrics = _in_file_order(f, "metrics", metrics)
    params = _in_file_order(f, "params", params)
    keep = np.flatnonzero(done)
    res = Results(
        path=str(path), attrs=attrs, study=study if isinstance(study, dict) else {},
        run_id=run_id[keep], sample_id=sample_id[keep], variant_id=variant_id[keep],
        status=status[keep], status_names=_status_names(status_ds),
        wall_time_s=wall[keep], message=[message[i] for i in keep],
        variant_names=variant_names,
        factors={k: v[keep] for k, v in factors.items()},
        params={k: v[keep] for k, v in params.items()}, param_pointers=pointers,
        metrics={k: v[keep] for k, v in metrics.items()}, metric_units=units,
        metric_definitions=definitions, param_describe=describe,
        reference_name=reference_name)
    res.attrs["runs_not_done"] = int(n - keep.size)
    if "design" in f and "unit_point" in f["design"]:
        res.design_points = np.asarray(f["design"]["unit_point"][()], dtype=float)
        res.design_columns = _strings_attr(f["design"].attrs.get("columns", []))
    if with_trajectories:
        _read_trajectories(f, res)
    return res
