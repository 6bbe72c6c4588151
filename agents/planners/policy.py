"""``policy``: the learned PPO policy, deterministic, one forward pass per section.

Section i = n-2 .. 1: the observation the environment would give in that state,
``problem.observe(section, J)``, goes through the policy network's mean head (no sampling), the action
is clipped to [-1, 1]^3 and placed with ``problem.place``. No collision query is made (the observation's
rays are counted in ``rays``); the answer is verified by ``problem.evaluate`` like every other method.

The network runs in numpy (:class:`NumpyPolicy`): torch costs ~50-100 us per call for one observation,
numpy ~10 us for the small MLPs shipped here. The weights come from ``model.npz`` written beside the SB3
zip at training time, or, for a zip without one (e.g. trained by rl-baselines3-zoo), from the zip itself
(torch is imported then). ``tests/test_policy.py`` checks that numpy and torch give the same action.

A model is refused with :class:`ModelMismatch` (one line on the command line) when it was trained for
another chain, another observation layout (``gsj_env.OBS_VERSION``) or another observation size.
"""

from __future__ import annotations

import os
from importlib import resources

import numpy as np

from ..errors import UserError
from ..metadata import read_metadata
from .base import ModelMismatch, Planner, Proposal

__all__ = ["NumpyPolicy", "PolicyPlanner", "make", "default_model_path", "export_numpy", "load_policy",
           "ACTIVATIONS", "Observer", "check_model"]

#: the shipped model (agents/models/), trained by the command in docs/training.md
DEFAULT_MODEL = "tunnelreach_ppo.zip"

ACTIVATIONS = {
    "tanh": np.tanh,
    "relu": lambda x: np.maximum(x, 0.0),
    "elu": lambda x: np.where(x > 0, x, np.expm1(np.minimum(x, 0.0))),
    "leaky_relu": lambda x: np.where(x > 0, x, 0.01 * x),
    "silu": lambda x: x / (1.0 + np.exp(-x)),
    "identity": lambda x: x,
}
_TORCH_NAMES = {"Tanh": "tanh", "ReLU": "relu", "ELU": "elu", "LeakyReLU": "leaky_relu", "SiLU": "silu",
                "Identity": "identity"}


def default_model_path() -> str:
    """Path of the shipped policy ``agents/models/tunnelreach_ppo.zip``."""
    return str(resources.files("agents").joinpath("models", DEFAULT_MODEL))


def _npz_path(model_path: str) -> str:
    root, ext = os.path.splitext(model_path)
    return (root if ext == ".zip" else model_path) + ".npz"


class NumpyPolicy:
    """The actor (and critic) of an SB3 ``MlpPolicy`` as numpy arrays.

    pi : list of (W (out, in), b (out,)) hidden layers of the actor; ``action`` the (W, b) of the mean
    head; vf / ``value`` likewise for the critic; ``log_std`` (act_dim,); ``activation`` a name of
    :data:`ACTIVATIONS`; ``low``, ``high`` the action bounds. All float64 (the torch net is float32: the
    actions agree to ~1e-6).
    """

    def __init__(self, pi, action, vf, value, log_std, activation: str, low, high, meta: dict | None = None):
        if activation not in ACTIVATIONS:
            raise ModelMismatch(f"activation {activation!r} not supported (known: {', '.join(ACTIVATIONS)})")
        self.pi = [(np.asarray(W, float), np.asarray(b, float)) for W, b in pi]
        self.action = (np.asarray(action[0], float), np.asarray(action[1], float))
        self.vf = [(np.asarray(W, float), np.asarray(b, float)) for W, b in vf]
        self.value_head = (np.asarray(value[0], float), np.asarray(value[1], float))
        self.log_std = np.asarray(log_std, float)
        self.activation = activation
        self._act = ACTIVATIONS[activation]
        self.low = np.asarray(low, float)
        self.high = np.asarray(high, float)
        self.meta = dict(meta or {})
        # transposed copies: x @ W.T is one call per layer for (d,) and (K, d) inputs alike
        self._piT = [(W.T.copy(), b) for W, b in self.pi]
        self._vfT = [(W.T.copy(), b) for W, b in self.vf]
        self._aT = (self.action[0].T.copy(), self.action[1])
        self._vT = (self.value_head[0].T.copy(), self.value_head[1])

    @property
    def obs_dim(self) -> int:
        first = self.pi[0][0] if self.pi else self.action[0]
        return int(first.shape[1])

    @property
    def act_dim(self) -> int:
        return int(self.action[0].shape[0])

    @property
    def std(self) -> np.ndarray:
        return np.exp(self.log_std)

    def _check(self, obs):
        x = np.asarray(obs, dtype=float)
        if x.shape[-1] != self.obs_dim:
            raise ModelMismatch(f"observation of size {x.shape[-1]}, the model expects {self.obs_dim}")
        return x

    def mean(self, obs) -> np.ndarray:
        """Unclipped Gaussian mean for (d,) or (K, d) observations."""
        x = self._check(obs)
        for WT, b in self._piT:
            x = self._act(x @ WT + b)
        WT, b = self._aT
        return x @ WT + b

    def act(self, obs) -> np.ndarray:
        """The deterministic action (SB3 ``predict(deterministic=True)``): the mean clipped to the bounds."""
        return np.clip(self.mean(obs), self.low, self.high)

    def value(self, obs) -> np.ndarray:
        """Critic V(s) for (d,) or (K, d) observations (shape () or (K,))."""
        x = self._check(obs)
        for WT, b in self._vfT:
            x = self._act(x @ WT + b)
        WT, b = self._vT
        return (x @ WT + b)[..., 0]

    # ------------------------------------------------------------------ io
    def save(self, path: str) -> str:
        arrays = {"log_std": self.log_std, "low": self.low, "high": self.high,
                  "action_W": self.action[0], "action_b": self.action[1],
                  "value_W": self.value_head[0], "value_b": self.value_head[1]}
        for k, (W, b) in enumerate(self.pi):
            arrays[f"pi{k}_W"], arrays[f"pi{k}_b"] = W, b
        for k, (W, b) in enumerate(self.vf):
            arrays[f"vf{k}_W"], arrays[f"vf{k}_b"] = W, b
        arrays = {k: v.astype(np.float32) for k, v in arrays.items()}   # torch's own precision: exact
        arrays["activation"] = np.array(self.activation)
        np.savez(path, **arrays)
        return path

    @classmethod
    def load_npz(cls, path: str, meta: dict | None = None) -> "NumpyPolicy":
        with np.load(path, allow_pickle=False) as z:
            d = {k: z[k] for k in z.files}
        try:
            pi = [(d[f"pi{k}_W"], d[f"pi{k}_b"]) for k in range(sum(1 for x in d if x.startswith("pi") and x.endswith("_W")))]
            vf = [(d[f"vf{k}_W"], d[f"vf{k}_b"]) for k in range(sum(1 for x in d if x.startswith("vf") and x.endswith("_W")))]
            return cls(pi, (d["action_W"], d["action_b"]), vf, (d["value_W"], d["value_b"]), d["log_std"],
                       str(d["activation"]), d["low"], d["high"], meta)
        except KeyError as exc:
            raise ModelMismatch(f"{path}: not a gsj policy export (missing {exc})") from None

    @classmethod
    def from_sb3(cls, model, meta: dict | None = None) -> "NumpyPolicy":
        """From a loaded SB3 PPO (or its policy): MlpPolicy with a Box action space, no gSDE."""
        policy = getattr(model, "policy", model)
        if getattr(policy, "use_sde", False):
            raise ModelMismatch("gSDE policies are not supported by the numpy policy")
        ext = policy.mlp_extractor

        def layers(seq):
            out, act = [], None
            for m in seq:
                name = type(m).__name__
                if name == "Linear":
                    out.append((m.weight.detach().cpu().double().numpy(), m.bias.detach().cpu().double().numpy()))
                elif name in _TORCH_NAMES:
                    a = _TORCH_NAMES[name]
                    if act not in (None, a):
                        raise ModelMismatch(f"mixed activations ({act}, {a}) are not supported")
                    act = a
                else:
                    raise ModelMismatch(f"layer {name} not supported by the numpy policy")
            return out, act

        pi, act_pi = layers(ext.policy_net)
        vf, act_vf = layers(ext.value_net)
        act = act_pi or act_vf or "identity"
        if act_vf not in (None, act):
            raise ModelMismatch(f"actor ({act}) and critic ({act_vf}) activations differ")
        feat = type(policy.features_extractor).__name__
        if feat != "FlattenExtractor":
            raise ModelMismatch(f"features extractor {feat} not supported (MlpPolicy's FlattenExtractor only)")
        space = policy.action_space
        an, vn = policy.action_net, policy.value_net
        return cls(pi, (an.weight.detach().double().numpy(), an.bias.detach().double().numpy()), vf,
                   (vn.weight.detach().double().numpy(), vn.bias.detach().double().numpy()),
                   policy.log_std.detach().double().numpy(), act, space.low, space.high, meta)


def export_numpy(model_path: str) -> str:
    """Write ``model.npz`` (numpy weights) beside an SB3 ``model.zip``; returns its path."""
    from stable_baselines3 import PPO

    model = PPO.load(model_path, device="cpu")
    return NumpyPolicy.from_sb3(model).save(_npz_path(model_path))


def load_policy(model_path: str | None = None) -> NumpyPolicy:
    """The numpy policy of ``model_path`` (default: the shipped model) with its metadata.

    FileNotFoundError when the zip (or npz) is missing; ModelMismatch for a file that is not a policy."""
    path = model_path or default_model_path()
    path = os.fspath(path)
    npz = _npz_path(path)
    if not os.path.isfile(path) and not os.path.isfile(npz):
        raise FileNotFoundError(2, "no such model file", path)
    try:
        meta = read_metadata(path) or {}          # the JSON beside the zip, as gsj train writes it
    except UserError as exc:
        raise ModelMismatch(str(exc)) from None
    if os.path.isfile(npz):
        pol = NumpyPolicy.load_npz(npz, meta)
    else:
        from stable_baselines3 import PPO

        try:
            model = PPO.load(path, device="cpu")
        except Exception as exc:   # a zip that SB3 cannot read: bad file, other algorithm
            raise ModelMismatch(f"{path}: not a loadable PPO model ({type(exc).__name__}: {exc})") from None
        pol = NumpyPolicy.from_sb3(model, meta)
        if not meta:
            pol.meta = {"obs_shape": [int(x) for x in model.observation_space.shape],
                        "action_shape": [int(x) for x in model.action_space.shape]}
    pol.meta.setdefault("path", path)
    return pol


# ------------------------------------------------------------------------------------ checks
def _obs_version():
    try:
        import gsj_env
    except ImportError:
        return None
    return getattr(gsj_env, "OBS_VERSION", None)


def check_model(policy: NumpyPolicy, problem) -> None:
    """Raise ModelMismatch unless ``policy`` was trained for ``problem``'s chain and observation."""
    meta = policy.meta
    where = meta.get("path", "the model")
    chain = problem.chain
    mc = meta.get("chain")
    if mc:
        if int(mc.get("n", -1)) != chain.n:
            raise ModelMismatch(f"{where} was trained for an arm of n = {mc.get('n')} joints, this problem has n = {chain.n}")
        for key in ("lengths", "twists", "beta_lo", "beta_hi", "gamma_lo", "gamma_hi"):
            want = np.asarray(mc.get(key, []), float)
            have = np.asarray(getattr(chain, key), float)
            if want.shape != have.shape or not np.allclose(want, have, rtol=1e-6, atol=1e-9):
                raise ModelMismatch(f"{where} was trained for another arm ({key} {np.round(want, 4).tolist()} "
                                    f"vs {np.round(have, 4).tolist()})")
        if abs(float(mc.get("link_radius", chain.link_radius)) - chain.link_radius) > 1e-9:
            raise ModelMismatch(f"{where} was trained for link radius {mc['link_radius']}, the arm has {chain.link_radius}")
    ver = meta.get("obs_version")
    cur = _obs_version()
    if ver is not None and cur is not None and str(ver) != str(cur):
        raise ModelMismatch(f"{where} was trained with observation version {ver!r}, the environment now "
                            f"builds {cur!r}: retrain it (docs/training.md)")
    probe = meta.get("obs_probe")
    if probe is not None and not meta.get("_probe_ok"):
        from agents.train import observation_probe

        now = observation_probe(chain)
        if len(now) != len(probe) or np.max(np.abs(np.asarray(now) - np.asarray(probe))) > 2e-4:
            raise ModelMismatch(f"{where} was trained on another observation (its probe state, the paper's world, "
                                f"is observed differently by this gsj_env): retrain it (docs/training.md)")
        meta["_probe_ok"] = True       # checked once per loaded model
    if policy.act_dim != 3:
        raise ModelMismatch(f"{where} has {policy.act_dim} actions per section, the placement takes 3")
    if not hasattr(problem, "observe") and not hasattr(problem, "consts"):
        raise ModelMismatch("this gsj_env has no Problem.observe(section, J): the learned planners cannot "
                            "rebuild the policy's observation")


# ------------------------------------------------------------------------------------- observation
class Observer:
    """Builds, for a Problem, exactly the observation the environment returns in a state (section, J).

    Normally this is ``Problem.observe(section, J)`` (with the spec built once per chain). Earlier
    layouts of ``gsj_env.observation`` held the clearance of the link placed last (``last_clearance``),
    which the env knows from its step and ``Problem.observe`` does not: when the layout has that block,
    it is measured here with ``problem.link_clearance`` (one counted collision query per section; the
    tip link's from ``problem.tip_clearance``), so that the planner feeds the network what it was
    trained on. tests/test_policy.py checks the equality along env episodes."""

    def __init__(self):
        self._specs = {}

    def spec(self, problem):
        key = id(problem.consts)
        spec = self._specs.get(key)
        if spec is None or spec[0] is not problem.consts:
            from gsj_env.observation import ReachObservation

            spec = (problem.consts, ReachObservation(problem.consts))
            self._specs = {key: spec}
        return spec[1]

    def __call__(self, problem, section: int, J, last_clearance: float | None = None) -> np.ndarray:
        """The observation before placing ``section``; ``last_clearance``: the clearance of link
        section+2 (O_{section+1} - O_{section+2}) when the caller already measured it (no query then)."""
        spec = self.spec(problem)
        if "last_clearance" not in spec.blocks:
            try:
                return np.asarray(problem.observe(section, J, spec=spec), float)
            except TypeError:            # a Problem.observe without the spec argument
                return np.asarray(problem.observe(section, J), float)
        n = problem.n
        if last_clearance is not None:
            lc = float(last_clearance)
        elif section == n - 2 and hasattr(problem, "tip_clearance"):
            lc = float(problem.tip_clearance)
        else:
            lc = float(problem.link_clearance(J[section + 1], J[section + 2]))
        rows = [tuple(float(x) for x in row) for row in np.asarray(J, float)]
        return np.asarray(spec.build(problem, section, rows, None, lc), float)


def warm_up(problem, observer) -> None:
    """One-time per-world set-up outside the decision's clock and counters (``Planner.solve`` calls
    ``check_problem`` first): gsj_env builds its ray-casting mesh lazily at the first ray (~50 ms), and
    the tip link's clearance once per target. Counters are restored, so ``rays``/``queries`` stay the
    decision's own."""
    q, r = getattr(problem, "query_count", None), getattr(problem, "ray_count", None)
    observer(problem, problem.sections[0], problem.start())
    if q is not None:
        problem.query_count = q
    if r is not None:
        problem.ray_count = r


# ------------------------------------------------------------------------------------- planner
class PolicyPlanner(Planner):
    """Deterministic policy rollout: per section one observation, one forward pass, one placement."""

    name = "policy"
    stochastic = False

    def __init__(self, model: str | None = None):
        self.model_path = os.fspath(model) if model is not None else default_model_path()
        self.policy = load_policy(self.model_path)
        self.observe = Observer()

    def options(self) -> dict:
        return {"model": self.model_path}

    def check_problem(self, problem) -> None:
        check_model(self.policy, problem)
        dim = self.policy.obs_dim
        got = self.observe.spec(problem).size
        if got != dim:
            raise ModelMismatch(f"{self.model_path}: trained on observations of size {dim}, the environment "
                                f"builds {got}: retrain it (docs/training.md)")
        warm_up(problem, self.observe)

    def plan(self, problem, rng: np.random.Generator) -> Proposal:
        J = problem.start()
        pol = self.policy
        for section in problem.sections:
            a = pol.act(self.observe(problem, section, J))
            pl = problem.place(section, J, a)
            if not pl.ok:
                return Proposal(None, reason=f"dead end at section {section}", dead_end=True)
            J = problem.with_joint(J, section, pl.joint)
        return Proposal(J)


def make(model: str | None = None) -> PolicyPlanner:
    """Registry factory of ``policy`` (``policy:model=path/to/model.zip``)."""
    return PolicyPlanner(model=model)
