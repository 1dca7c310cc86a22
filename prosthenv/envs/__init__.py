"""Gymnasium environments of prosthenv."""

from prosthenv.envs.transfemoral import TransfemoralWalkEnv

__all__ = ["TransfemoralWalkEnv"]
