#!/usr/bin/python3
"""thumbnail - write a smaller copy of a PNG (for the README): average K x K pixel blocks.

    thumbnail.py IN.png OUT.png [K]

K (default 2) is a whole number from 1 to the smaller side of IN.png.  Exit 2
with one line on stderr on bad input, 1 if OUT.png cannot be written.
"""
import os
import sys

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    ap.add_argument("src", metavar="IN.png")
    ap.add_argument("out", metavar="OUT.png")
    ap.add_argument("k", metavar="K", nargs="?", type=int, default=2)
    a = ap.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import numpy as np
    try:
        img = mpimg.imread(a.src)
    except OSError as e:
        cavcsv.fail(a.src, f"cannot read PNG: {e.strerror or e}")
    except (ValueError, SyntaxError) as e:  # PIL: not a PNG, or a truncated one
        cavcsv.fail(a.src, f"cannot read PNG: {e}")
    if img.ndim == 2:
        img = img[:, :, None]
    if not 1 <= a.k <= min(img.shape[0], img.shape[1]):
        raise cavcsv.InputError(f"arguments: K = {a.k}: must be from 1 to "
                                f"{min(img.shape[0], img.shape[1])}, the smaller side of {a.src}")
    k = a.k
    h, w = (img.shape[0] // k) * k, (img.shape[1] // k) * k
    small = img[:h, :w].reshape(h // k, k, w // k, k, -1).mean(axis=(1, 3))
    if small.shape[2] == 1:
        small = small[:, :, 0]
    try:
        mpimg.imsave(a.out, np.clip(small, 0.0, 1.0))
    except (OSError, ValueError) as e:
        raise cavcsv.OutputError(f"{a.out}: cannot write: {getattr(e, 'strerror', None) or e}") \
            from None
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
