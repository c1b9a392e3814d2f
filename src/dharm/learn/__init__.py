"""Learned IK (extra ``learn``): data sets, training (torch, CPU), compiled inference.

A small network proposes a configuration for a target pose and the arm's current
configuration, away from the parallel-index warning zone; ``robot.ik(T, q0,
warm_start=model)`` starts the verified solver from that proposal. torch is imported
only by `train` and `dharm.learn.torch_kinematics`: a trained model runs without it.
"""

from dharm.learn.dataset import (
    P_MAX,
    SEED_JITTER,
    SEED_POSE_NOISE,
    Dataset,
    from_log,
    load_dataset,
    make_dataset,
)
from dharm.learn.model import LearnedIK, load
from dharm.learn.training import (
    DEFAULT_SAMPLES,
    EPOCHS,
    HIDDEN,
    P_THRESHOLD,
    P_WEIGHT,
    SEED_P_WEIGHT,
    train,
)

__all__ = [
    "DEFAULT_SAMPLES",
    "Dataset",
    "EPOCHS",
    "HIDDEN",
    "LearnedIK",
    "P_MAX",
    "P_THRESHOLD",
    "P_WEIGHT",
    "SEED_JITTER",
    "SEED_P_WEIGHT",
    "SEED_POSE_NOISE",
    "from_log",
    "load",
    "load_dataset",
    "make_dataset",
    "train",
]
