"""Handing work from rospy's callback threads to the step thread, which runs it between two ticks."""
import collections
import threading

import rospy


class Request:
    """Work a ROS callback hands to the step thread, which runs it between two ticks."""

    def __init__(self, fn):
        self.fn, self.done, self.result, self.error = fn, threading.Event(), None, None


class Handoff:
    """The queue of Requests: call() on a rospy thread waits until drain() on the step thread ran it."""

    def __init__(self, stop, pacer=None):
        self.requests = collections.deque()
        self.stop = stop             # the step loop's stop flag: a waiting call gives up when it is set
        self.pacer = pacer

    def call(self, fn):
        """Run fn on the step thread and return its result, or raise what it raised (rospy threads)."""
        req = Request(fn)
        self.requests.append(req)
        if self.pacer is not None:
            self.pacer.wake()           # a paced step thread runs requests while it waits
        while not req.done.wait(0.1):
            if self.stop.is_set() or rospy.is_shutdown():
                raise rospy.ServiceException('turtlesim is shutting down')
        if req.error is not None:
            raise req.error
        return req.result

    def drain(self):
        """Run every queued request (step thread)."""
        while self.requests:
            req = self.requests.popleft()
            try:
                req.result = req.fn()
            except Exception as e:          # handed back to the service caller
                req.error = e
            req.done.set()
