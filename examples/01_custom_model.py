"""Declare a new system (a double pendulum on a Lissajous pivot) from kinematics; record and serve it."""

from __future__ import annotations

import argparse

import pendviz
from pendviz.mechanics import Lissajous, ModelDefinition
from pendviz.record import record
from pendviz.viewer import Viewer


def declare(s):  # s: pendviz.mechanics.PlanarSystem
    s.title = "Double pendulum on a Lissajous pivot"
    s.description = "Two uniform rods; the pivot moves as x = Ax sin(wx t), y = Ay sin(wy t)."
    m1 = s.parameter("m1", 1.0, unit="kg", positive=True, role="inertia")
    m2 = s.parameter("m2", 0.5, unit="kg", positive=True, role="inertia")
    l1 = s.parameter("l1", 1.0, unit="m", positive=True, role="geometry")
    l2 = s.parameter("l2", 0.7, unit="m", positive=True, role="geometry")
    g = s.parameter("g", 9.81, unit="m/s^2", nonnegative=True, role="gravity")
    ax, ay = (s.parameter(n, v, unit="m", role="pivot") for n, v in (("ax", 0.05), ("ay", 0.03)))
    wx, wy = (s.parameter(n, v, unit="rad/s", role="frequency") for n, v in (("wx", 3.0), ("wy", 4.0)))
    c = s.parameter("c", 0.01, unit="N*m*s", nonnegative=True, role="damping")
    M0 = s.parameter("M0", 0.1, unit="N*m", role="forcing")
    W = s.parameter("W", 2.5, unit="rad/s", role="frequency")
    th1 = s.coordinate("theta1", description="angle of rod 1")
    th2 = s.coordinate("theta2", description="angle of rod 2")
    pivot = s.pivot(Lissajous(ax, ay, wx, wy), parameters=("ax", "ay"))
    elbow = s.point("elbow", pivot + l1 * s.e(th1))
    s.point("tip", elbow + l2 * s.e(th2))
    rod1, rod2 = ({"type": "rod", "width": 0.04, "from": a, "to": b} for a, b in (("pivot", "elbow"), ("elbow", "tip")))
    s.rigid_body("rod1", m1, pivot + l1 / 2 * s.e(th1), th1, m1 * l1**2 / 12, shape=rod1)
    s.rigid_body("rod2", m2, elbow + l2 / 2 * s.e(th2), th2, m2 * l2**2 / 12, shape=rod2)
    s.gravity(g)
    s.damper("shoulder", c, th1.diff(s.t))
    s.damper("elbow", c, th2.diff(s.t) - th1.diff(s.t))
    s.harmonic("torque", "moment", M0, W, th1)


DEFINITION = ModelDefinition("double-lissajous", declare, initial_state=lambda m: [0.4, -0.2, 0.0, 0.0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a short run")
    args = parser.parse_args()
    model = pendviz.build_model(DEFINITION, c=0.02)
    result = record(model, t_end=2.0 if args.smoke else 20.0)  # recordings/double-lissajous.*
    viewer = Viewer(model, port=0 if args.smoke else 8080, t_end=2.0 if args.smoke else None)
    files = ", ".join(map(str, result.paths))
    print(
        f"{model}: ω = {model.natural_frequencies().round(4)} rad/s; {result.message}; wrote {files}; at {viewer.url}"
    )
    _ = args.smoke or input("press Enter to stop the viewer\n")
    viewer.stop()


if __name__ == "__main__":
    main()
