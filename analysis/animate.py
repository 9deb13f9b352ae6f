#!/usr/bin/python3
"""animate - turn the sumo-gui frames of a run into an animated GIF.

    animate.py FRAMES_DIR OUT.gif [MS_PER_FRAME] [--crop]

FRAMES_DIR holds frame_<t_s>.png as `cavsim run ... --screenshots DIR[:S]`
writes them (DIR/<case>/); they are taken in the order of their plant time.
MS_PER_FRAME (default 200) is a whole number of milliseconds, at least 1.
--crop cuts every frame to the rows the road occupies (the non-white band,
the same for all frames) plus a margin.  Uses Pillow (python3-pil, which
python3-matplotlib pulls in).  Prints the number of frames written.  Exit 2
with one line on stderr on bad input, 1 if OUT.gif cannot be written.
"""
import glob
import os
import re
import sys

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402


def frame_time(path):
    m = re.search(r"frame_(\d+)\.png$", path)
    return int(m.group(1)) if m else -1


def road_rows(frames, margin=20):
    """The rows of the band that is not white in any frame, with a margin."""
    from PIL import Image, ImageChops
    top, bottom = None, None
    for im in frames:
        bg = Image.new("RGB", im.size, (255, 255, 255))
        box = ImageChops.difference(im, bg).getbbox()
        if box:
            top = box[1] if top is None else min(top, box[1])
            bottom = box[3] if bottom is None else max(bottom, box[3])
    if top is None:
        return 0, frames[0].size[1]
    return max(0, top - margin), min(frames[0].size[1], bottom + margin)


def read_frame(path):
    """Frame path as RGB; InputError if it is not a readable image."""
    from PIL import Image
    try:
        with Image.open(path) as im:
            rgb = im.convert("RGB")
    except OSError as e:  # missing, unreadable, not an image, truncated
        cavcsv.fail(path, f"cannot read frame: {e.strerror or e}")
    except (ValueError, SyntaxError) as e:
        cavcsv.fail(path, f"cannot read frame: {e}")
    return rgb


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    ap.add_argument("frames_dir", metavar="FRAMES_DIR")
    ap.add_argument("out", metavar="OUT.gif")
    ap.add_argument("ms", metavar="MS_PER_FRAME", nargs="?", type=int, default=200)
    ap.add_argument("--crop", action="store_true")
    a = ap.parse_args(argv)
    if a.ms < 1:
        raise cavcsv.InputError(f"arguments: MS_PER_FRAME = {a.ms}: must be at least 1")
    if not os.path.isdir(a.frames_dir):
        cavcsv.fail(a.frames_dir, "no such directory")
    paths = sorted(glob.glob(os.path.join(glob.escape(a.frames_dir), "frame_*.png")),
                   key=frame_time)
    if not paths:
        cavcsv.fail(a.frames_dir, "no frame_*.png")
    frames = [read_frame(p) for p in paths]
    if a.crop:
        top, bottom = road_rows(frames)
        frames = [im.crop((0, top, im.size[0], bottom)) for im in frames]
    try:
        frames[0].save(a.out, save_all=True, append_images=frames[1:],
                       duration=a.ms, loop=0)
    except (OSError, ValueError) as e:
        raise cavcsv.OutputError(f"{a.out}: cannot write: {getattr(e, 'strerror', None) or e}") \
            from None
    print(f"{len(frames)} frames -> {a.out}")
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
