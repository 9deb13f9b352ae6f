"""Turn the sumo-gui frames of a run into an animated GIF.

usage: /usr/bin/python3 analysis/animate.py FRAMES_DIR OUT.gif [MS_PER_FRAME] [--crop]

FRAMES_DIR holds frame_<t_s>.png as `cavsim run ... --screenshots DIR[:S]`
writes them (DIR/<case>/); they are taken in the order of their plant time.
--crop cuts every frame to the rows the road occupies (the non-white band,
the same for all frames) plus a margin.  Uses Pillow (python3-pil, which
python3-matplotlib pulls in).  Prints the number of frames written.
"""
import glob
import os
import re
import sys

from PIL import Image, ImageChops


def frame_time(path):
    m = re.search(r"frame_(\d+)\.png$", path)
    return int(m.group(1)) if m else -1


def road_rows(frames, margin=20):
    """The rows of the band that is not white in any frame, with a margin."""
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


def main(argv):
    crop = "--crop" in argv
    args = [a for a in argv if a != "--crop"]
    if len(args) not in (2, 3):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    paths = sorted(glob.glob(os.path.join(args[0], "frame_*.png")), key=frame_time)
    if not paths:
        print(f"analysis: {args[0]}: no frame_*.png", file=sys.stderr)
        return 2
    ms = int(args[2]) if len(args) == 3 else 200
    try:
        frames = [Image.open(p).convert("RGB") for p in paths]
    except OSError as e:
        print(f"analysis: cannot read a frame: {e}", file=sys.stderr)
        return 2
    if crop:
        top, bottom = road_rows(frames)
        frames = [im.crop((0, top, im.size[0], bottom)) for im in frames]
    frames[0].save(args[1], save_all=True, append_images=frames[1:], duration=ms, loop=0)
    print(f"{len(frames)} frames -> {args[1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
