"""The node's own services (spawn, kill, clear, reset, ~snapshot), their work run on the step thread."""
import rospy
from std_srvs.srv import Empty, EmptyResponse, Trigger, TriggerResponse
from turtlesim.srv import Kill, KillResponse, Spawn, SpawnResponse

from headless_turtlesim import png
from headless_turtlesim.kinematics import valid


class Services:
    """turtlesim's spawn, kill, clear and reset, and ~snapshot, on a World (callbacks: rospy threads)."""

    def __init__(self, world, snapshot_path):
        self.world = world
        self.snapshot_path = snapshot_path

    def advertise(self):
        """Offer the services, in the node's namespace (~snapshot in its private one)."""
        rospy.Service('spawn', Spawn, self.on_spawn)
        rospy.Service('kill', Kill, self.on_kill)
        rospy.Service('clear', Empty, self.on_clear)
        rospy.Service('reset', Empty, self.on_reset)
        rospy.Service('~snapshot', Trigger, self.on_snapshot)

    def on_spawn(self, req):
        if not valid(req.x, req.y, req.theta):
            rospy.logerr('Refusing to spawn [%s] at a non-finite or absurd pose (x=%g, y=%g, theta=%g)'
                         % (req.name, req.x, req.y, req.theta))
            raise rospy.ServiceException('spawn pose must be finite numbers')

        def run():
            name = self.world.spawn_turtle(req.name, req.x, req.y, req.theta)
            if not name:
                rospy.logerr('A turtled named [%s] already exists' % req.name)
                raise rospy.ServiceException('A turtle named [%s] already exists' % req.name)
            return SpawnResponse(name)
        return self.world.handoff.call(run)

    def on_kill(self, req):
        def run():
            if not self.world.kill_turtle(req.name):
                rospy.logerr('Tried to kill turtle [%s], which does not exist' % req.name)
                raise rospy.ServiceException('no turtle named [%s]' % req.name)
            return KillResponse()
        return self.world.handoff.call(run)

    def on_clear(self, _req):
        def run():
            rospy.loginfo('Clearing turtlesim.')
            self.world.clear()
            return EmptyResponse()
        return self.world.handoff.call(run)

    def on_reset(self, _req):
        def run():
            rospy.loginfo('Resetting turtlesim.')
            self.world.reset()
            return EmptyResponse()
        return self.world.handoff.call(run)

    def on_snapshot(self, _req):
        image = self.world.handoff.call(self.world.picture)
        try:
            png.write(self.snapshot_path, image)
        except OSError as e:
            rospy.logerr('Could not write snapshot %s: %s' % (self.snapshot_path, e))
            return TriggerResponse(False, str(e))
        rospy.loginfo('Wrote snapshot %s' % self.snapshot_path)
        return TriggerResponse(True, self.snapshot_path)
