"""Write a smaller copy of a PNG (for the README): average K x K pixel blocks.

usage: /usr/bin/python3 analysis/thumbnail.py IN.png OUT.png [K]
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402


def main(argv):
    if len(argv) not in (2, 3):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    k = int(argv[2]) if len(argv) == 3 else 2
    try:
        img = mpimg.imread(argv[0])
    except (OSError, ValueError) as e:
        print(f"analysis: {argv[0]}: cannot read PNG: {e}", file=sys.stderr)
        return 2
    h, w = (img.shape[0] // k) * k, (img.shape[1] // k) * k
    small = img[:h, :w].reshape(h // k, k, w // k, k, -1).mean(axis=(1, 3))
    mpimg.imsave(argv[1], np.clip(small, 0.0, 1.0))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
