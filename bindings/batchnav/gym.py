"""A gymnasium-style vector env over batchnav.BatchEnv, without a hard dependency on gymnasium.

    from batchnav.gym import BatchNavVectorEnv
    envs = BatchNavVectorEnv("configs/oracle.yaml", num_envs=8)
    obs, info = envs.reset(seed=0)
    obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())

It follows gymnasium's VectorEnv conventions (reset -> (obs, info), step -> 5-tuple of batched arrays, same-step
autoreset with the finished episodes' results in info["final_info"] / info["_final_info"]). When gymnasium is
installed, the spaces are gymnasium spaces; otherwise small stand-ins with the same attributes (n, shape,
dtype, sample, contains).

copy=False returns batchnav's zero-copy views (valid until the next step); copy=True returns copies that the
caller may keep, e.g. in a replay buffer.
"""
import numpy as np

from . import BatchEnv

try:
    import gymnasium as _gymnasium
except ImportError:
    _gymnasium = None


class Discrete:
    """Stand-in for gymnasium.spaces.Discrete (values 0..n-1)."""

    def __init__(self, n, seed=None):
        self.n, self.shape, self.dtype = int(n), (), np.dtype(np.int64)
        self.np_random = np.random.default_rng(seed)

    def seed(self, seed=None):
        self.np_random = np.random.default_rng(seed)

    def sample(self):
        return int(self.np_random.integers(self.n))

    def contains(self, x):
        return isinstance(x, (int, np.integer)) and 0 <= int(x) < self.n

    def __repr__(self):
        return f"Discrete({self.n})"


class MultiDiscrete:
    """Stand-in for gymnasium.spaces.MultiDiscrete: one Discrete(n) per env."""

    def __init__(self, nvec, seed=None):
        self.nvec = np.asarray(nvec, dtype=np.int64)
        self.shape, self.dtype = self.nvec.shape, np.dtype(np.int64)
        self.np_random = np.random.default_rng(seed)

    def seed(self, seed=None):
        self.np_random = np.random.default_rng(seed)

    def sample(self):
        return self.np_random.integers(self.nvec).astype(np.int64)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and np.issubdtype(x.dtype, np.integer) and bool(np.all((x >= 0) & (x < self.nvec)))

    def __repr__(self):
        return f"MultiDiscrete({self.nvec.tolist()})"


class Box:
    """Stand-in for gymnasium.spaces.Box."""

    def __init__(self, low, high, shape, dtype):
        self.low, self.high, self.shape, self.dtype = low, high, tuple(shape), np.dtype(dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all((x >= self.low) & (x <= self.high)))

    def __repr__(self):
        return f"Box({self.low}, {self.high}, {self.shape}, {self.dtype})"


def _spaces(env, batched):
    """Observation and action spaces of one env (batched=False) or of the batch."""
    n, h, w = env.num_envs, env.height, env.width
    lead = (n,) if batched else ()
    inf = np.inf
    if _gymnasium is not None:
        s = _gymnasium.spaces
        box, dictspace = (lambda lo, hi, shape, dt: s.Box(lo, hi, shape, dt)), s.Dict
        action = s.MultiDiscrete([4] * n) if batched else s.Discrete(4)
    else:
        box, dictspace = Box, dict
        action = MultiDiscrete([4] * n) if batched else Discrete(4)
    spaces = {
        "depth": box(0.0, float(env.max_depth_m), lead + (h, w), np.float32),
        "semantic": box(-1, np.iinfo(np.int32).max, lead + (h, w), np.int32),
        "position": box(-inf, inf, lead + (3,), np.float32),
        "yaw": box(-np.pi, np.pi, lead, np.float32),
        "objectgoal": box(-1, np.iinfo(np.int32).max, lead, np.int32),
        "collided": box(0, 1, lead, np.bool_),
    }
    if env.rgb_enabled:
        spaces["rgb"] = box(0, 255, lead + (h, w, 3), np.uint8)
    return dictspace(spaces), action


class BatchNavVectorEnv:
    """gymnasium.vector.VectorEnv-shaped wrapper; arguments as batchnav.BatchEnv, plus copy."""

    metadata = {"autoreset_mode": "same-step", "render_modes": []}
    render_mode = None

    def __init__(self, config="", num_envs=None, overrides=None, *, copy=False, **kwargs):
        self.env = BatchEnv(config, num_envs, overrides, **kwargs)
        self.num_envs = self.env.num_envs
        self.copy = copy
        self.single_observation_space, self.single_action_space = _spaces(self.env, batched=False)
        self.observation_space, self.action_space = _spaces(self.env, batched=True)
        self.closed = False

    def _out(self, obs):
        return {k: np.array(v) for k, v in obs.items()} if self.copy else obs

    def reset(self, *, seed=None, options=None):
        """Restarts the episode stream at the first episode. The simulation is deterministic (episodes in file
        order, config sim.seed); `seed` only seeds the action spaces' sample()."""
        if seed is not None:
            self.action_space.seed(seed)
            self.single_action_space.seed(seed)
        obs = self.env.reset()
        return self._out(obs), self.env.last_info

    def step(self, actions):
        obs, reward, terminated, truncated, info = self.env.step(actions)
        return self._out(obs), reward, terminated, truncated, info

    def close(self):
        self.env.close()
        self.closed = True

    @property
    def unwrapped(self):
        return self

    def __repr__(self):
        return f"BatchNavVectorEnv({self.env!r})"
