#!/usr/bin/env python3
"""make picture: rviz's view of a live square.launch run, as PNGs for the README.

Starts a virtual X server (Xvfb, Mesa's software OpenGL), runs
``roslaunch formation_stabilization square.launch rviz:=true`` on a private master with that
display, and grabs the screen (python3-pil's XCB grab) twice: while the turtles are on their way
(the shape error down to --midway of its first value: slots, goals and graph apart from the
robots) and once the formation node's status says the square is reached. At --real-time-factor
1 by default: rviz renders with llvmpipe on the CPU, and on a loaded machine it lags the
simulation (seen: 18 s of simulated time behind at 2x, load average 26 on 2 cores).
The screen is the size of the rviz window of rviz/formation.rviz, so the grab is the window.
Stops everything it started. Writes OUT/rviz.png and OUT/rviz_reached.png.
"""
import argparse
import os
import re
import subprocess
import sys
import threading
import time

from formation_common.processes import start_roslaunch, stop_roslaunch, wait_for_launch

RVIZ_CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'src', 'formation_bringup',
                           'rviz', 'formation.rviz')


def window_size(path=RVIZ_CONFIG):
    """(width, height) of the rviz window the config asks for (its Window Geometry)."""
    with open(path) as f:
        text = f.read()
    geometry = text[text.index('Window Geometry:'):]
    return (int(re.search(r'^  Width: (\d+)', geometry, re.M).group(1)),
            int(re.search(r'^  Height: (\d+)', geometry, re.M).group(1)))


def start_xvfb(width, height):
    """Xvfb on a free display (it picks the number and writes it to a pipe); (Popen, ':N')."""
    r, w = os.pipe()
    proc = subprocess.Popen(['Xvfb', '-displayfd', str(w), '-screen', '0', '%dx%dx24' % (width, height),
                             '-nolisten', 'tcp'], pass_fds=(w,), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    os.close(w)
    with os.fdopen(r) as f:
        number = f.readline().strip()
    if not number:
        proc.kill()
        raise RuntimeError('Xvfb did not start')
    return proc, ':' + number


def drawn_fraction(image, background=(40, 44, 52)):
    """Share of pixels that are neither the rviz background (formation.rviz) nor grey UI."""
    px = image.convert('RGB').getdata()
    colourful = sum(1 for r, g, b in px if max(r, g, b) - min(r, g, b) > 60 and (r, g, b) != background)
    return colourful / float(len(px))


def grab(display, path, settle):
    """Waits ``settle`` s of wall time (rviz draws what it last received), grabs the screen."""
    from PIL import ImageGrab
    time.sleep(settle)
    image = ImageGrab.grab(xdisplay=display)
    image.save(path)
    return image


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', default='doc', help='folder of the PNGs (default doc/)')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--real-time-factor', type=float, default=1.0)
    ap.add_argument('--midway', type=float, default=0.5, help='first picture at this share of the first '
                    'shape error (default 0.5)')
    ap.add_argument('--wall-limit', type=float, default=300.0)
    args = ap.parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    xvfb, display = start_xvfb(*window_size())
    os.environ['DISPLAY'] = display
    launch = None
    try:
        launch = start_roslaunch(['formation_stabilization', 'square.launch', 'rviz:=true', 'seed:=%d' % args.seed,
                                  'real_time_factor:=%g' % args.real_time_factor], quiet=True)
        return watch(launch, display, out, args)
    finally:
        if launch is not None:
            stop_roslaunch(launch)
        xvfb.terminate()
        xvfb.wait()


def watch(launch, display, out, args):
    import math
    import rospy
    from std_msgs.msg import Float64
    from formation_common.status import StatusWatcher
    deadline = time.monotonic() + args.wall_limit
    if not wait_for_launch(launch):
        print('picture: roslaunch did not come up', file=sys.stderr)
        return 1
    rospy.init_node('rviz_picture', disable_signals=True)
    status = StatusWatcher('/formation_stabilization/status')
    # on the way: the shape error (every update) down to --midway of its first value
    cond = threading.Condition()
    errors = []

    def on_error(msg):
        with cond:
            if math.isfinite(msg.data):
                errors.append(msg.data)
            cond.notify_all()
    rospy.Subscriber('/formation_stabilization/shape_error', Float64, on_error)

    def left():
        return max(0.0, deadline - time.monotonic())
    with cond:
        cond.wait_for(lambda: (errors and errors[-1] <= args.midway * errors[0]) or launch.poll() is not None,
                      timeout=left())
        midway = bool(errors) and errors[-1] <= args.midway * errors[0]
    if not midway:
        print('picture: the shape error never came down to %g of its first value' % args.midway, file=sys.stderr)
        return 1
    if not shoot(display, os.path.join(out, 'rviz.png'), 'on the way, shape error %.2f m' % errors[-1]):
        return 1
    st = status.wait(lambda s: s.reached or launch.poll() is not None, left())
    if st is None or not st.reached:
        print('picture: the square was not reached', file=sys.stderr)
        return 1
    return 0 if shoot(display, os.path.join(out, 'rviz_reached.png'),
                      '%s reached in %.1f s simulated' % (st.formation, st.reached_in)) else 1


def shoot(display, path, what):
    """Grabs the screen into ``path`` and checks that rviz drew something."""
    image = grab(display, path, settle=2.0)
    drawn = drawn_fraction(image)
    print('picture: %s (%s; %.1f %% of the screen in colour)' % (path, what, 100 * drawn))
    if drawn < 0.002:
        print('picture: rviz drew nothing in %s' % path, file=sys.stderr)
        return False
    return True


if __name__ == '__main__':
    sys.exit(main())
