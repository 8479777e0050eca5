#!/usr/bin/env python3
"""examples/analysis.ipynb runs top to bottom without an error (nbclient, Debian's
python3-nbclient, with the python3 kernel of python3-ipykernel), in well under a minute,
and is committed without outputs.

It runs from a copy in a temporary folder with only PYTHONPATH (the build tree's wetdem
package) set: WETDEM_BINARY is removed, and the notebook finds the `wetdem` command of its
`wetdem sweep` beside the module (wetdem.find_binary); the test checks it is the build's. Without the compiled extension, nbclient or a python3
kernel the test exits 77 (skipped) saying which.
"""
import os
import shutil
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(HERE, "..", ".."))
NOTEBOOK = os.path.join(SRC, "examples", "analysis.ipynb")


def skip(msg):
    print(f"SKIP: {msg}")
    sys.exit(77)


def main():
    import json

    # committed without outputs (check before anything can be skipped)
    with open(NOTEBOOK, encoding="utf-8") as f:
        raw = json.load(f)
    for k, cell in enumerate(raw["cells"]):
        if cell["cell_type"] == "code":
            assert cell.get("outputs") == [] and cell.get("execution_count") is None, \
                f"{NOTEBOOK}: cell {k} holds outputs; clear them before committing"

    try:
        import wetdem
    except ImportError as e:
        skip(f"cannot import wetdem ({e}); PYTHONPATH must hold build/<preset>/python")
    if not wetdem.have_extension:
        skip("the compiled extension wetdem._wetdem is not built (apt install pybind11-dev python3-dev, re-run cmake)")
    try:
        import nbformat
        from nbclient import NotebookClient
        from jupyter_client.kernelspec import KernelSpecManager, NoSuchKernel
    except ImportError as e:
        skip(f"nbclient is not installed ({e}): apt install python3-nbclient python3-ipykernel")
    try:
        KernelSpecManager().get_kernel_spec("python3")
    except NoSuchKernel:
        skip("no python3 Jupyter kernel: apt install python3-ipykernel")

    nb = nbformat.read(NOTEBOOK, as_version=4)
    # the kernel (Debian's python3 by its kernel.json) and the notebook's subprocesses
    # inherit this environment: the build's module and binary
    os.environ["PATH"] = "/usr/bin:" + os.environ.get("PATH", "")
    os.environ.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")  # the kernel debugger's frozen-modules note
    # absolute: the kernel runs in the copy's folder
    os.environ["PYTHONPATH"] = os.pathsep.join(os.path.abspath(p) for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p)
    # without WETDEM_BINARY: the notebook finds the command beside the module (wetdem.find_binary)
    given = os.environ.pop("WETDEM_BINARY", None)
    with tempfile.TemporaryDirectory(prefix="wetdem_nb_test_") as work:
        os.environ["WETDEM_NOTEBOOK_OUT"] = work
        # run from a copy in a folder of its own, away from the source tree
        copy_dir = os.path.join(work, "copy")
        os.makedirs(copy_dir)
        shutil.copy(NOTEBOOK, copy_dir)
        client = NotebookClient(nb, timeout=240, kernel_name="python3", resources={"metadata": {"path": copy_dir}})
        t0 = time.time()
        client.execute()
        dt = time.time() - t0
        assert os.path.isfile(os.path.join(work, "tiny_sweep", "sweep.csv")), "the notebook's sweep wrote no sweep.csv"
    printed = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                      if o.get("output_type") == "stream")
    if given:  # the command the notebook found is the build's (the one ctest names)
        assert os.path.realpath(given) in printed, (given, printed[:500])
    n_code = sum(1 for c in nb.cells if c.cell_type == "code")
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, errors
    images = sum(1 for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                 if "image/png" in o.get("data", {}))
    print(f"analysis.ipynb: {n_code} code cells executed in {dt:.1f} s, {images} figures, no errors")
    assert images >= 3, f"expected at least 3 figures, got {images}"
    return 0


if __name__ == "__main__":
    sys.exit(main())
