#!/usr/bin/env bats
# sumo-gui under Xvfb (xvfb-run, Debian's xvfb): a --gui run gives the
# summary of the headless run, its screenshots are frames of that run and
# analysis/animate.py turns them into a GIF; a sumo-gui started by hand
# with --remote-port and -S serves a whole cavsim command without anyone
# pressing play, and only one.
load helper


# Every column of a summary.csv but wall_s and cavsim_version.
summary_cols() {
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_s" || $i == "cavsim_version") skip[i] = 1 }
             { s = ""; for (i = 1; i <= NF; i++) if (!skip[i]) s = s $i ","; print s }' "$1"
}

@test "--gui under Xvfb: the headless summary, and a frame every 120 s of every run" {
    run "$CAVSIM" run scenarios/short.ini --plant sumo --case adaptive --out "$T/h"
    assert_success
    run xvfb-run -a -s "-screen 0 1920x1080x24" "$CAVSIM" run scenarios/short.ini --gui \
        --screenshots "$T/shots:120" --case adaptive --out "$T/g"
    assert_success
    assert_equal "$(summary_cols "$T/g/summary.csv")" "$(summary_cols "$T/h/summary.csv")"
    # 0.2 h = 720 s: frames at the first steps at or after 0, 120, ..., 600 s
    for c in adaptive none nowaves; do
        assert_equal "$(ls "$T/shots/$c" | tr '\n' ' ')" \
            "frame_00000.png frame_00122.png frame_00241.png frame_00360.png frame_00482.png frame_00601.png "
    done
    # PNGs of the window's size that show the road and its grey humans
    run "$PYTHON" -c '
import sys
from PIL import Image
im = Image.open(sys.argv[1]).convert("RGB")
grey = sum(1 for p in im.getdata() if p == (128, 128, 128))
print(im.size[0], im.size[1], grey > 50)' "$T/shots/adaptive/frame_00360.png"
    assert_output "1600 200 True"
    run "$PYTHON" analysis/animate.py "$T/shots/adaptive" "$T/a.gif" 100 --crop
    assert_success
    run "$PYTHON" -c '
import sys
from PIL import Image
print(Image.open(sys.argv[1]).n_frames)' "$T/a.gif"
    assert_output 6
}

@test "--screenshots without sumo-gui is refused in one line" {
    run "$CAVSIM" run scenarios/short.ini --plant sumo --screenshots "$T/s" --sumo-binary sumo \
        --out "$T/x"
    assert_failure
    assert_output --partial "screenshots need sumo-gui"
    [ "${#lines[@]}" -eq 1 ]
}

@test "a sumo-gui started with -S and --remote-port serves one command, no play pressed" {
    port=$(( 20000 + $$ % 20000 ))
    cat > "$T/attach.sh" <<SH
sumo-gui -n build/sumo/freeway.net.xml --remote-port $port -S > "$T/gui.log" 2>&1 &
g=\$!
sleep 2
timeout 120 "$CAVSIM" run scenarios/short.ini --sumo-connect localhost:$port --case adaptive \
    --out "$T/c" > "$T/c.out" 2> "$T/c.err"
echo "first \$?"
timeout 60 "$CAVSIM" run scenarios/short.ini --sumo-connect localhost:$port --case none \
    --out "$T/c2" > /dev/null 2> "$T/c2.err"
echo "second \$?"
kill \$g 2> /dev/null
wait \$g 2> /dev/null
exit 0
SH
    run xvfb-run -a -s "-screen 0 1920x1080x24" sh "$T/attach.sh"
    assert_line "first 0"
    assert_line "second 1"
    "$CAVSIM" run scenarios/short.ini --plant sumo --case adaptive --out "$T/h" > /dev/null
    assert_equal "$(summary_cols "$T/c/summary.csv")" "$(summary_cols "$T/h/summary.csv")"
    assert_equal "$(wc -l < "$T/c2.err")" 1
    grep -q "serves one cavsim command" "$T/c2.err"
}
