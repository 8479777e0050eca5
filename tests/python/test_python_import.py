#!/usr/bin/env python3
"""`import wetdem` where the compiled extension was built for another Python: the readers
still work, and wetdem.Simulation raises an ImportError naming both Python versions and the
way out (python/wetdem/__init__.py _other_python), not Python's "circular import".

A copy of the package with a stand-in extension file tagged for Python 3.99 (never this
interpreter); runs without the compiled extension.
"""
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(HERE, "..", ".."))


def main():
    tmp = tempfile.mkdtemp(prefix="wetdem_pyimport_")
    try:
        pkg = os.path.join(tmp, "wetdem")
        shutil.copytree(os.path.join(SRC, "python", "wetdem"), pkg,
                        ignore=shutil.ignore_patterns("__pycache__", "*.so"))
        with open(os.path.join(pkg, "_wetdem.cpython-399-x86_64-linux-gnu.so"), "wb") as f:
            f.write(b"\x7fELF not loadable here")
        code = ("import wetdem\n"
                "assert not wetdem.have_extension and callable(wetdem.read_run)\n"
                "try:\n    wetdem.Simulation()\n"
                "except ImportError as e:\n    print(e)\n"
                "else:\n    raise SystemExit('no ImportError')\n")
        env = dict(os.environ, PYTHONPATH=tmp)
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp)
        print(r.stdout, r.stderr)
        assert r.returncode == 0, r.returncode
        here = f"Python {sys.version_info.major}.{sys.version_info.minor}"
        for w in ("built for Python 3.99", f"this is {here}", "-DWETDEM_PYTHON_EXECUTABLE"):
            assert w in r.stdout, w
        assert "circular import" not in r.stdout
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("import for another Python: the message names both versions")
    return 0


if __name__ == "__main__":
    sys.exit(main())
