"""Gymnasium and PettingZoo environments over the trial's own stages (extra ``rl``).

``import sim.envs`` registers ``epso-sim/Warehouse-v0`` with Gymnasium (sim.envs.single: one robot
learns, the others follow their plans with the chosen avoidance); ``sim.envs.vector_env(n, workers=2,
...)`` (or ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``) steps n of them in
worker processes, a batch per message (sim.envs.vector); ``sim.envs.parallel_env(...)`` builds the
PettingZoo ParallelEnv (sim.envs.parallel: one agent per robot). Underneath,
sim.envs.fleet drives the stages run_trial builds (sim.trial.trial_stages), one control tick per
step; sim.envs.config holds the checked keywords and the reward terms, sim.envs.spaces the
observation and action forms. Imports gymnasium and pettingzoo; nothing else imports this package.
"""

import gymnasium

from sim.envs.config import EnvConfig, RewardParams, make_config
from sim.envs.parallel import FleetParallelEnv, parallel_env
from sim.envs.single import WarehouseEnv
from sim.envs.vector import FleetVectorEnv, vector_env

ENV_ID = "epso-sim/Warehouse-v0"
if ENV_ID not in gymnasium.registry:
    gymnasium.register(ENV_ID, entry_point="sim.envs.single:WarehouseEnv",
                       vector_entry_point="sim.envs.vector:FleetVectorEnv")

__all__ = ["ENV_ID", "EnvConfig", "FleetParallelEnv", "FleetVectorEnv", "RewardParams", "WarehouseEnv", "make_config",
           "parallel_env", "vector_env"]
