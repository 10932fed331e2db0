"""A double pendulum declared without shapes."""

from pendviz.mechanics import ModelDefinition


def declare(s):
    s.title = "Double pendulum, no shapes"
    m = s.parameter("m", 1.0, unit="kg", positive=True, role="inertia")
    l = s.parameter("l", 1.0, unit="m", positive=True, role="geometry")
    g = s.parameter("g", 9.81, unit="m/s^2", nonnegative=True, role="gravity")
    a = s.coordinate("a", description="rod 1")
    b = s.coordinate("b", description="rod 2")
    elbow = s.point("elbow", l * s.e(a))
    s.point("tip", elbow + l * s.e(b))
    s.rigid_body("rod1", m, l / 2 * s.e(a), a, m * l**2 / 12)
    s.rigid_body("rod2", m, elbow + l / 2 * s.e(b), b, m * l**2 / 12)
    s.gravity(g)


DEFINITION = ModelDefinition("no-shapes", declare, initial_state=lambda m: [0.5, -0.3, 0.0, 0.0])
