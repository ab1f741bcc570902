"""Scoring against ground truth: detections, SLAM trajectories, whole missions."""
