"""Gymnasium environments of prosthenv."""

from prosthenv.envs.transfemoral import TransfemoralWalkEnv
from prosthenv.envs.transtibial import TranstibialWalkEnv

__all__ = ["TransfemoralWalkEnv", "TranstibialWalkEnv"]
