"""Input checks shared by every node (hybrid_sa.protocol.validation)."""

import math

from hybrid_sa.protocol.validation import frame_problem, sender_problem, velocity_problem


def test_frame_problem_accepts_listed_frames_with_or_without_the_leading_slash():
    accepted = {"base_link", "world", ""}
    assert frame_problem("base_link", accepted) is None
    assert frame_problem("/world", accepted) is None
    assert frame_problem("", accepted) is None
    assert frame_problem("tool0", accepted) == "frame 'tool0' not in ['', 'base_link', 'world']"
    assert frame_problem("", {"base_link"}) is not None  # no frame only where listed


def test_velocity_problem_names_non_finite_and_too_fast_commands():
    assert velocity_problem([0.3, 0.4, 0.0], 0.5) is None
    assert "non-finite" in velocity_problem([math.nan, 0.0, 0.0], 0.5)
    assert "above the limit" in velocity_problem([0.5, 0.1, 0.0], 0.5)


def test_sender_problem_accepts_only_the_allowed_node_names():
    assert sender_problem("/goal_detector", {"/goal_detector"}) is None
    assert sender_problem("/rostopic_4242", {"/goal_detector"}) == "sent by /rostopic_4242, not by /goal_detector"
    assert sender_problem("?", {"/goal_detector", "/play"}) == "sent by ?, not by /goal_detector or /play"
