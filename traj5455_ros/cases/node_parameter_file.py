"""One node's values from a ROS 2 parameter file (``--params-file``), without ROS.

So that the closed-loop simulation runs with the very files the launch file passes to the
nodes (``config/planner.yaml``, ``config/gantry.yaml``). A file maps node names (or the
wildcard ``/**``) to ``ros__parameters``; the node's own section overrides the wildcard,
as rcl applies them. Nested mappings (parameter namespaces) are flattened with dots.
"""

from __future__ import annotations

from .case_file import YamlFileError, read_yaml

from ..core.errors import InputError
__all__ = ["NodeParameterFileError", "load_node_parameters"]

_WILDCARDS = ("/**", "**")


class NodeParameterFileError(InputError):
    """A parameter file that cannot be read; the message names the file and the problem."""


def _flatten(mapping: dict, prefix: str = "") -> dict[str, object]:
    flat = {}
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(_flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


def load_node_parameters(path, node_name: str) -> dict[str, object]:
    """``{parameter: value}`` for ``node_name`` (no leading slash) in the file at ``path``."""
    try:
        document = read_yaml(path)
    except YamlFileError as error:
        raise NodeParameterFileError(f"{path}: {error}") from None
    if not isinstance(document, dict):
        raise NodeParameterFileError(f"{path}: must map node names to ros__parameters")
    values: dict[str, object] = {}
    for key in (*_WILDCARDS, node_name, f"/{node_name}"):
        section = document.get(key)
        if section is None:
            continue
        if not isinstance(section, dict) or not isinstance(section.get("ros__parameters"), dict):
            raise NodeParameterFileError(f"{path}: {key}: must hold a ros__parameters mapping")
        values.update(_flatten(section["ros__parameters"]))
    return values
