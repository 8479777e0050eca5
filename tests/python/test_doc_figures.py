#!/usr/bin/env python3
"""The figures under docs/images are what the current plot code draws from docs/data.

scripts/make_doc_figures.py redraws every figure whose data is kept in docs/data into a
temporary folder; each must have the committed PNG's pixels (a stale image, drawn by
older code or from other data, fails). Every PNG under docs/images is either drawn there
or listed in its NOT_MADE with the reason. The check must be able to fail: a committed
PNG with one pixel changed is found stale, and a PNG the script does not know is found.
"""
import os
import shutil
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(SRC, "scripts"))
os.environ["MPLBACKEND"] = "Agg"

import make_doc_figures as M  # noqa: E402


def fail(msg):
    print(f"test_doc_figures: FAIL: {msg}")
    sys.exit(1)


def main():
    try:
        import matplotlib  # noqa: F401
    except ImportError as e:
        print(f"test_doc_figures: skipped ({e})")
        sys.exit(77)
    problems = M.check()
    if problems:
        fail("\n  " + "\n  ".join(problems))
    with tempfile.TemporaryDirectory() as tmp:
        made = M.make_all(tmp)
        if len(made) < 2:
            fail(f"only {len(made)} figures drawn from docs/data: {sorted(made)}")
        # deterministic: a second drawing gives the same pixels
        again = M.make_all(os.path.join(tmp, "again"))
        for rel, p in made.items():
            if not M.same_image(p, again[rel]):
                fail(f"{rel}: two drawings differ")
        # the comparison sees one changed pixel
        import matplotlib.image as mpimg
        rel, p = sorted(made.items())[0]
        img = mpimg.imread(p).copy()
        img[img.shape[0] // 2, img.shape[1] // 2, 0] = 1.0 - img[img.shape[0] // 2, img.shape[1] // 2, 0]
        bad = os.path.join(tmp, "bad.png")
        mpimg.imsave(bad, img)
        if M.same_image(os.path.join(M.IMAGES, rel), bad):
            fail(f"{rel}: a changed pixel is not seen")
        # a PNG under docs/images that the script does not know is reported
        fake = tempfile.mkdtemp()
        try:
            shutil.copytree(M.IMAGES, os.path.join(fake, "images"))
            shutil.copy(p, os.path.join(fake, "images", "unknown_figure.png"))
            old = M.IMAGES
            M.IMAGES = os.path.join(fake, "images")
            try:
                found = [q for q in M.check() if q.startswith("unknown_figure.png")]
            finally:
                M.IMAGES = old
            if not found:
                fail("a PNG that no script draws is not reported")
        finally:
            shutil.rmtree(fake, ignore_errors=True)
    # every reason of NOT_MADE names a file that exists
    for rel in M.NOT_MADE:
        if not os.path.exists(os.path.join(M.IMAGES, rel)):
            fail(f"NOT_MADE lists {rel}, which is not under docs/images")
    for rel, d in sorted(M.pending().items()):
        print(f"  pending: {rel} ({d} not collected)")
    print(f"test_doc_figures: {len(made)} figures current, {len(M.NOT_MADE)} not drawn (their data is not kept), "
          f"{len(M.pending())} pending: ok")


if __name__ == "__main__":
    main()
