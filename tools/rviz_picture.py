#!/usr/bin/env python3
"""make picture: rviz's view of a live square.launch run, as PNGs for the README.

Starts a virtual X server (Xvfb, Mesa's software OpenGL), runs
``roslaunch formation_stabilization square.launch rviz:=true`` on a private master with that
display, and grabs the screen (python3-pil's XCB grab) twice: while the turtles are on their way
(the shape error down to --midway of its first value: slots, goals and graph apart from the
robots) and once the square is reached (held 1 s under the formation node's reached_tolerance).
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

from formation_stabilization.roslaunch_process import start_roslaunch, stop_roslaunch, wait_for_launch

RVIZ_CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'src', 'formation_stabilization',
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
    ap.add_argument('--real-time-factor', type=float, default=2.0)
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
    import rospy
    from std_msgs.msg import Float64
    deadline = time.monotonic() + args.wall_limit
    if not wait_for_launch(launch):
        print('picture: roslaunch did not come up', file=sys.stderr)
        return 1
    rospy.init_node('rviz_picture', disable_signals=True)
    tol = rospy.get_param('/formation_stabilization/reached_tolerance', 0.1)
    cond = threading.Condition()
    state = {'first': None, 'err': None, 'below': None, 'midway': False, 'reached': False}

    def on_error(msg):
        now = rospy.get_time()
        with cond:
            state['err'] = msg.data
            if state['first'] is None:
                state['first'] = msg.data
            state['midway'] |= msg.data <= args.midway * state['first']
            state['below'] = (state['below'] or now) if msg.data < tol else None
            state['reached'] |= state['below'] is not None and now - state['below'] >= 1.0
            cond.notify_all()
    rospy.Subscriber('/formation_stabilization/shape_error', Float64, on_error)
    for key, name in (('midway', 'rviz.png'), ('reached', 'rviz_reached.png')):
        with cond:
            ok = cond.wait_for(lambda: state[key] or launch.poll() is not None,
                               timeout=max(0.0, deadline - time.monotonic()))
        if not ok or not state[key]:
            print('picture: the square was not %s (last shape error %s)' % (key, state['err']), file=sys.stderr)
            return 1
        path = os.path.join(out, name)
        image = grab(display, path, settle=1.0)
        drawn = drawn_fraction(image)
        print('picture: %s at t=%.1f s simulated, shape error %.2f m (%.1f %% of the screen drawn)'
              % (path, rospy.get_time(), state['err'], 100 * drawn))
        if drawn < 0.002:
            print('picture: rviz drew nothing in %s' % path, file=sys.stderr)
            return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
