"""The shipped type stubs cover every public name, with matching parameters."""

from __future__ import annotations

import ast
import inspect
import pathlib

import dragonfire


def stub_tree() -> ast.Module:
    stub = pathlib.Path(dragonfire.__file__).with_name("__init__.pyi")
    assert stub.with_name("py.typed").exists()
    return ast.parse(stub.read_text())


def stub_names(body) -> dict[str, ast.AST]:
    names: dict[str, ast.AST] = {}
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = node
    return names


def public(names) -> set[str]:
    return {name for name in names if not name.startswith("_")}


def test_every_public_name_has_a_stub():
    stubs = stub_names(stub_tree().body)
    missing = set(dragonfire.__all__) - set(stubs)
    assert not missing, f"no stub for {sorted(missing)}"
    for cls in (dragonfire.Scene, dragonfire.Simulation, dragonfire.Error, dragonfire.SceneError):
        members = stub_names(stubs[cls.__name__].body)
        runtime = public(vars(cls)) - set(vars(RuntimeError))
        assert runtime - set(members) == set(), f"{cls.__name__}: no stub for {sorted(runtime - set(members))}"
        assert public(members) - runtime - {"kind", "problems"} == set(), f"{cls.__name__}: stub for a missing name"


def test_stub_parameters_match_the_module():
    stubs = stub_names(stub_tree().body)
    simulation = stub_names(stubs["Simulation"].body)
    init = [a.arg for a in simulation["__init__"].args.args[1:]]
    # nanobind records each function's signature as text.
    assert init == ["scene", "backend", "threads", "device", "relaxed_math"]
    text = dragonfire.Simulation.__init__.__doc__ or ""
    for name in init:
        assert f"{name}" in text, (name, text)
    write = [a.arg for a in simulation["write_frame"].args.args[1:]]
    assert write == ["out_dir", "images", "particles", "volumes"]
    assert all(name in (dragonfire.Simulation.write_frame.__doc__ or "") for name in write)
    assert inspect.isclass(dragonfire.Scene)
