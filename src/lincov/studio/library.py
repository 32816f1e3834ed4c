"""The sensor palette: the built-in library's sensors and the mission's own.

Library files are read with ruamel.yaml's safe loader (data only); what a
sensor offers (error terms, implementations, associated bodies) is what the
manifestation dialog needs."""
from __future__ import annotations

from ruamel.yaml import YAML
from ruamel.yaml.error import YAMLError

from lincov.spec.places import library_root


def _entry(name: str, d: dict, include: str | None) -> dict:
    d = d if isinstance(d, dict) else {}
    terms = d.get("error_terms") or {}
    impls = d.get("implementations") or {}
    assoc = d.get("associated_bodies") or {}
    return {
        "name": name,
        "label": str(d.get("label") or name),
        "description": " ".join(str(d.get("description") or "").split()),
        "error_terms": [str(t) for t in terms] if isinstance(terms, dict) else [],
        "implementations": [str(i) for i in impls] if isinstance(impls, dict) else [],
        "default_implementation": str(d.get("default_implementation") or "") or None,
        "associated_bodies": [str(a) for a in assoc] if isinstance(assoc, dict) else [],
        "include": include,
    }


def library_sensors() -> list[dict]:
    root = library_root() / "sensors"
    out = []
    yaml = YAML(typ="safe")
    for path in sorted(root.glob("*.yaml")):
        try:
            data = yaml.load(path.read_text(encoding="utf-8")) or {}
        except (OSError, YAMLError):
            continue
        for name, d in (data.get("sensors") or {}).items():
            out.append(_entry(str(name), d, f"lib:sensors/{path.stem}"))
    return out


def mission_sensors(tree) -> list[dict]:
    sensors = (tree or {}).get("sensors") if isinstance(tree, dict) else None
    if not isinstance(sensors, dict):
        return []
    return [_entry(str(n), d, None) for n, d in sensors.items()]
