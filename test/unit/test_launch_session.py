"""LaunchSession.wait_for_nodes: a master that is not up yet, or another XML-RPC server answering on
its port (a demo run met roslaunch's own server there: 'method "getSystemState" is not supported'),
is waited out, not a crash."""

import xmlrpc.client

import pytest

from wind_turbine_inspection.ros.launch_session import LaunchError, LaunchSession


class FakeProcess:
    returncode = None

    def poll(self):
        return None


def session_answering(answers):
    session = LaunchSession("wind_turbine_inspection", "sim.launch")
    session._process = FakeProcess()
    replies = iter(answers)

    def node_names():
        reply = next(replies)
        if isinstance(reply, Exception):
            raise reply
        return reply
    session.node_names = node_names
    return session


def test_a_foreign_server_or_a_master_not_up_is_waited_out():
    session = session_answering([ConnectionRefusedError(), xmlrpc.client.Fault(1, "method not supported"),
                                 ["/sim"], ["/sim", "/mission"]])
    session.wait_for_nodes(["/sim", "/mission"], timeout=10.0)


def test_a_master_that_never_comes_up_times_out_with_a_clear_error():
    session = session_answering([xmlrpc.client.Fault(1, "method not supported")] * 100)
    with pytest.raises(LaunchError, match="timed out after 0.5 s waiting for /sim"):
        session.wait_for_nodes(["/sim"], timeout=0.5)
