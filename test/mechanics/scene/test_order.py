"""The order of placing several objects (impulse_ros.mechanics.scene.order)."""
from impulse_ros.mechanics import Pose2D
from impulse_ros.mechanics.scene.order import Placement, placement_order

R = 0.03


def place(name, start, goal):
    return Placement(name, R, Pose2D(*start, 0.0), Pose2D(*goal, 0.0))


def test_an_object_whose_way_crosses_another_s_goal_goes_first():
    # b's goal lies on a's way: a first, though b's goal came first.
    b = place('b', (0.0, 0.5), (0.3, 0.0))
    a = place('a', (0.0, 0.0), (0.6, 0.0))
    assert placement_order([b, a], 0.02) == ['a', 'b']


def test_an_object_in_the_way_moves_out_of_it_first():
    a = place('a', (0.0, 0.0), (0.6, 0.0))
    b = place('b', (0.3, 0.0), (0.3, 0.4))      # b lies on a's way, its goal off it
    assert placement_order([a, b], 0.02) == ['b', 'a']


def test_a_goal_behind_an_object_would_block_its_approach():
    a = place('a', (0.0, 0.0), (0.5, 0.0))
    b = place('b', (0.0, 0.4), (-0.09, 0.0))     # where the striker comes in behind a
    assert placement_order([b, a], 0.02) == ['a', 'b']


def test_independent_goals_keep_their_order_and_a_cycle_is_broken_by_it():
    far = [place('a', (0.0, 0.0), (0.0, 0.4)), place('b', (0.5, 0.0), (0.5, -0.4))]
    assert placement_order(far, 0.02) == ['a', 'b']
    swap = [place('a', (0.0, 0.0), (0.4, 0.0)), place('b', (0.4, 0.0), (0.0, 0.0))]
    assert placement_order(swap, 0.02) == ['a', 'b']
