"""ctest package.python_module: the package `cmake --install` put under the prefix is the one
that imports (its Python files and its compiled core, not the build tree's), lists the built-in
vehicles and reports bad input as the documented keelson.InputError (a ValueError, exit code 2).

    python3 python_module.py PREFIX/lib/python3.X/dist-packages
"""

import pathlib
import sys

site = pathlib.Path(sys.argv[1]).resolve()
sys.path.insert(0, str(site))
import keelson  # noqa: E402

where = pathlib.Path(keelson.__file__).resolve()
if site not in where.parents:
    sys.exit(f"imported {where}, not the installed package under {site}")
core = pathlib.Path(keelson._keelson.__file__).resolve()
if site not in core.parents:
    sys.exit(f"imported the core {core}, not the installed one under {site}")
if "remus100" not in keelson.vehicles():
    sys.exit("the installed module lists no built-in remus100")
try:
    keelson.Vehicle("no-such-vehicle")
    sys.exit("an unknown vehicle was accepted")
except keelson.InputError as e:
    if not isinstance(e, ValueError) or e.exit_code != 2:
        sys.exit(f"InputError is not the documented ValueError with exit code 2: {e!r}")
print(f"installed keelson at {where.parent}: ok")
