"""The official reader's view of CommonRoad files: commonroad-io (pinned in the test venv)
opens each file named on the command line and prints, as JSON, what egolab's reader must
agree with: the time step, every lanelet's id, bounds and links, and every obstacle's id,
rectangle and states (initial state first, then the trajectory), and the planning
problems' ids, initial poses and goals."""

import json
import sys
import warnings

from commonroad.common.file_reader import CommonRoadFileReader

warnings.simplefilter("ignore")


def state(s):
    return [int(s.time_step), float(s.position[0]), float(s.position[1]), float(s.orientation)]


def obstacle(o):
    states = [state(o.initial_state)]
    prediction = getattr(o, "prediction", None)
    if prediction is not None and getattr(prediction, "trajectory", None) is not None:
        states += [state(s) for s in prediction.trajectory.state_list]
    return {
        "id": int(o.obstacle_id),
        "length": float(o.obstacle_shape.length),
        "width": float(o.obstacle_shape.width),
        "states": states,
    }


def interval(value):
    return None if value is None else [float(value.start), float(value.end)]


def xy(point):
    """A centre as commonroad-io gives it: a shapely Point (2026.1) or an array."""
    if hasattr(point, "x"):
        return [float(point.x), float(point.y)]
    return [float(point[0]), float(point[1])]


def goals(problem):
    """Each goal state's time-step, velocity and orientation intervals, and its area:
    lanelet ids where the file names lanelets (commonroad-io keeps them apart), else the
    rectangles (centre, length, width, orientation)."""
    out = []
    by_lanelets = problem.goal.lanelets_of_goal_position or {}
    for i, s in enumerate(problem.goal.state_list):
        position = getattr(s, "position", None)
        shapes = getattr(position, "shapes", None) or ([position] if position is not None else [])
        out.append({
            "time": interval(getattr(s, "time_step", None)),
            "velocity": interval(getattr(s, "velocity", None)),
            "orientation": interval(getattr(s, "orientation", None)),
            "lanelets": sorted(int(l) for l in by_lanelets[i]) if i in by_lanelets else None,
            "rectangles": None if i in by_lanelets or position is None else [
                [*xy(r.center), float(r.length), float(r.width), float(r.orientation)]
                for r in shapes
            ],
        })
    return out


out = {}
for path in sys.argv[1:]:
    scenario, problems = CommonRoadFileReader(path).open()
    out[path] = {
        "dt": float(scenario.dt),
        "lanelets": [
            {
                "id": int(l.lanelet_id),
                "left": [[float(x), float(y)] for x, y in l.left_vertices],
                "right": [[float(x), float(y)] for x, y in l.right_vertices],
                "predecessors": sorted(int(p) for p in l.predecessor),
                "successors": sorted(int(p) for p in l.successor),
            }
            for l in scenario.lanelet_network.lanelets
        ],
        "dynamic": [obstacle(o) for o in scenario.dynamic_obstacles],
        "static": [obstacle(o) for o in scenario.static_obstacles],
        "planning_problems": sorted(int(p) for p in problems.planning_problem_dict),
        "goals": [goals(p) for _, p in sorted(problems.planning_problem_dict.items())],
        "planning_starts": [
            [float(p.initial_state.position[0]), float(p.initial_state.position[1]),
             float(p.initial_state.orientation)]
            for _, p in sorted(problems.planning_problem_dict.items())
        ],
    }
print(json.dumps(out))
