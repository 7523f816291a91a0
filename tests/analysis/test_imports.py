"""The import graph of analysis/: no module reaches the engine (LAMMPS, MPI, powderpack,
the compiled law), and each layer imports only the layers below it."""
from __future__ import annotations

import ast
import json
import pkgutil
import subprocess
import sys
from pathlib import Path

from analysis.paths import REPO_ROOT

# what the NumPy twin of the law and the post-processing never reach: the engine, the
# driver, MPI, and the compiled law (loaded through ctypes)
ENGINE = ("lammps", "powderpack", "mpi4py", "ctypes")


def _analysis_modules():
    """(name, source file) of the analysis package and every module in it, found by
    walking the package (a new module is covered without being listed here)."""
    import analysis

    found = [("analysis", analysis.__file__)]
    for info in pkgutil.walk_packages(analysis.__path__, "analysis."):
        found.append((info.name, info.module_finder.find_spec(info.name).origin))
    return sorted(found)


def _imported_names(name, path):
    """Every module an import statement of the module's source names, wherever the
    statement stands (module level or inside a function), relative imports resolved; an
    import by computed name (importlib.import_module, __import__) or NumPy's ctypes loader
    is returned as <...>, since its target is not in the statement."""
    tree = ast.parse(Path(path).read_text(encoding="utf-8"), path)
    package = name if Path(path).name == "__init__.py" else name.rpartition(".")[0]
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package.rsplit(".", node.level - 1)[0] if node.level else ""
            module = ".".join(part for part in (base, node.module) if part)
            names += [module, *(f"{module}.{alias.name}" for alias in node.names)]
        elif isinstance(node, ast.Attribute) and node.attr in ("import_module", "ctypeslib"):
            names.append(f"<{node.attr}>")
        elif isinstance(node, ast.Name) and node.id == "__import__":
            names.append("<__import__>")
    return names


def test_analysis_import_graph_reaches_no_engine():
    """analysis/ (the NumPy twin of the law, the sampling, the measurement and the
    post-processing) stands without LAMMPS and the C++: no import statement of any of its
    modules, at module level or inside a function, names lammps, powderpack, mpi4py or
    ctypes, and none imports by a computed name.  The source is read rather than run
    because this project's engine imports are lazy (inside functions): a module can reach
    LAMMPS without loading it at import, and only its statements show that.  A fresh
    interpreter that imports every module then holds none of those packages and has mapped
    no library of build/laws (the plugin, the law's C ABI)."""
    modules = _analysis_modules()
    assert {"analysis.model.forces", "analysis.model.collision", "analysis.sample.packing",
            "analysis.post.report"} <= {m for m, _ in modules}
    bad = [f"{m}: {n}" for m, path in modules for n in _imported_names(m, path)
           if n.startswith("<") or n.split(".")[0] in ENGINE]
    assert not bad, "analysis reaches the engine:\n" + "\n".join(bad)
    code = ("import importlib, json, sys\n"
            f"for m in {[m for m, _ in modules]!r}:\n    importlib.import_module(m)\n"
            "try:\n    maps = open('/proc/self/maps').read()\n"
            "except OSError:\n    maps = ''\n"
            "print(json.dumps({'modules': sorted(sys.modules), 'maps': maps}))")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO_ROOT, capture_output=True,
                         text=True, check=True, timeout=300).stdout
    loaded = json.loads(out)
    assert not [m for m in loaded["modules"] if m.split(".")[0] in ("lammps", "powderpack", "mpi4py")]
    assert str(REPO_ROOT / "build" / "laws") not in loaded["maps"]


# the layers of analysis/ and what each may import of the others (README.md, "Layout")
LAYERS = {"analysis.model": (), "analysis.sample": ("analysis.model",),
          "analysis.post": ("analysis.model", "analysis.sample")}


def _layer(name):
    return next((layer for layer in LAYERS if name == layer or name.startswith(layer + ".")), None)


def _layer_violations(name, path):
    """The imports of module ``name`` (source ``path``) that reach a layer above its own."""
    own = _layer(name)
    allowed = (own, *LAYERS[own]) if own else ()
    return [f"{name}: {n}" for n in _imported_names(name, path)
            if _layer(n) is not None and _layer(n) not in allowed]


def test_analysis_layers_import_only_the_layers_below(tmp_path):
    """model imports nothing of sample or post, sample nothing of post, and the top-level
    helpers (errors, paths, atomic_write, table_file) none of the layers; read from the import
    statements, wherever they stand.  Every module of analysis/ but those helpers lies in
    one of the layers, and the check finds a planted upward import in each form."""
    modules = _analysis_modules()
    helpers = {"analysis", "analysis.errors", "analysis.paths", "analysis.atomic_write", "analysis.table_file"}
    assert not [m for m, _ in modules if m not in helpers and _layer(m) is None]
    bad = [v for m, path in modules for v in _layer_violations(m, path)]
    assert not bad, "an analysis layer imports a layer above it:\n" + "\n".join(bad)
    for statement in ("from analysis.post.fit import MODELS", "from analysis import sample",
                      "import analysis.post.figures", "from ..post import fit"):
        planted = tmp_path / "planted.py"
        planted.write_text(f"def f():\n    {statement}\n", encoding="utf-8")
        assert _layer_violations("analysis.model.planted", planted), statement
    assert not _layer_violations("analysis.post.planted", planted)
