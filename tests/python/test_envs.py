"""The Python face: Gymnasium conformance, determinism, the native vector env, video, bad input."""

from __future__ import annotations

import re
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hrigym  # noqa: F401  (registers the environments)

IDS = ["hrigym/HandoverH2R-v0", "hrigym/HandoverR2H-v0", "hrigym/Telemanip-v0"]
#: Privileged observation length and default action length of each env.
SHAPES = {IDS[0]: (121, 7), IDS[1]: (121, 7), IDS[2]: (61, 16)}


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gymnasium.make(env_id).unwrapped)
        env = gymnasium.make(env_id)  # the default passive checker wraps it
        env.reset(seed=0)
        env.step(env.action_space.sample())
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", IDS)
def test_spaces_and_step_api(env_id):
    env = gymnasium.make(env_id, privileged=True)
    n_obs, n_act = SHAPES[env_id]
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float64 and obs.shape == env.observation_space.shape == (n_obs,)
    assert env.action_space.shape == (n_act,) and env.action_space.dtype == np.float64
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)
    assert isinstance(reward, float) and isinstance(terminated, bool) and isinstance(truncated, bool)
    assert {"success", "failure", "min_human_distance", "jerk", "time"} <= set(info)
    if env_id != IDS[2]:
        assert 0.0 <= info["closest_handover"] < 2.0
    else:
        assert "closest_handover" not in info
    if env_id == IDS[2]:
        assert {"angle_mse", "lag", "packet_loss", "mean_delay", "grip_losses"} <= set(info)
        with pytest.raises(ValueError, match="hand_targets"):
            gymnasium.make(env_id, action_mode="ee_delta")
    else:
        joint = gymnasium.make(env_id, action_mode="joint_targets")
        assert joint.action_space.shape == (23,)
        tracked = gymnasium.make(env_id, action_mode={"ee_delta": {"track": True}})
        assert tracked.action_space.shape == (7,)
        tracked.reset(seed=3)
        tracked.step(tracked.action_space.sample())
        with pytest.raises(ValueError, match="trak"):
            gymnasium.make(env_id, action_mode={"ee_delta": {"trak": True}})


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_observations(env_id):
    def run(seed):
        env = gymnasium.make(env_id)
        env.action_space.seed(seed)
        out = [env.reset(seed=seed)[0]]
        for _ in range(20):
            out.append(env.step(env.action_space.sample())[0])
        return np.array(out)

    a, b, c = run(7), run(7), run(8)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("env_id", [IDS[1], IDS[2]])
def test_vector_env_matches_single_envs(env_id):
    n = 3
    a_len = SHAPES[env_id][1]
    vec = gymnasium.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    assert vec.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    singles = [gymnasium.make(env_id).unwrapped for _ in range(n)]
    obs_v, _ = vec.reset(seed=10)
    obs_s = np.array([e.reset(seed=10 + i)[0] for i, e in enumerate(singles)])
    assert np.array_equal(obs_v, obs_s)
    rng = np.random.default_rng(0)
    for _ in range(15):
        actions = rng.uniform(-1, 1, size=(n, a_len))
        obs_v, rew_v, term_v, trunc_v, _ = vec.step(actions)
        for i, e in enumerate(singles):
            o, r, t, tr, _ = e.step(actions[i])
            assert np.array_equal(obs_v[i], o) and rew_v[i] == r and term_v[i] == t and trunc_v[i] == tr
    # The outputs are preallocated buffers, reused by every step.
    assert vec.step(np.zeros((n, a_len)))[0] is obs_v


def test_record_video_writes_a_file(tmp_path):
    env = gymnasium.make(IDS[1], render_mode="rgb_array", width=320, height=240)
    frame = env.reset(seed=0) and env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8 and frame.std() > 5
    env = gymnasium.wrappers.RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda k: True, disable_logger=True)
    env.reset(seed=0)
    for _ in range(10):
        env.step(env.action_space.sample())
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1
    import subprocess

    probe = subprocess.run(
        ["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries", "stream=nb_read_frames,width,height", "-of", "csv=p=0", str(videos[0])],
        capture_output=True,
        text=True,
    )
    assert probe.returncode == 0, probe.stderr
    width, height, frames = probe.stdout.strip().split(",")
    # The reset frame and one per step were captured (11); moviepy's writer was seen to encode 10.
    assert (int(width), int(height)) == (320, 240) and int(frames) in (10, 11), probe.stdout


def test_bad_input_raises_clear_exceptions():
    env = gymnasium.make(IDS[0])
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(np.zeros(7))
    raw = gymnasium.make(IDS[0]).unwrapped
    with pytest.raises(ValueError, match="before reset"):
        raw.step(np.zeros(7))
    raw.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(6,\)"):
        raw.step(np.zeros(6))
    with pytest.raises(ValueError, match="expected a real number type"):
        raw.step(np.array(["a"] * 7))
    with pytest.raises(ValueError, match="NaN"):
        raw.step(np.full(7, np.nan))
    with pytest.raises(ValueError, match="infinite|inf"):
        raw.step(np.full(7, np.inf))
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        raw.step(np.full(7, 3.0))
    with pytest.raises(ValueError, match="unknown field `colour`"):
        gymnasium.make(IDS[0], colour="red")
    with pytest.raises(ValueError, match="goal_jitter"):
        gymnasium.make(IDS[0], goal_jitter=5.0)
    # A float where an integer belongs: named, and the number shown short (never 309 digits).
    with pytest.raises(ValueError, match="participants") as bad:
        gymnasium.make(IDS[0], participants=1e308)
    assert re.search(r"1e\+?308", str(bad.value)) and "0" * 30 not in str(bad.value), str(bad.value)
    with pytest.raises(ValueError, match="unknown task"):
        hrigym.HrigymEnv(task="juggling")
    # Step after the end of an episode without reset.
    raw = gymnasium.make(IDS[0], time_limit=0.04).unwrapped
    raw.reset(seed=0)
    raw.step(np.zeros(7))
    _, _, term, trunc, _ = raw.step(np.zeros(7))
    assert term or trunc
    with pytest.raises(ValueError, match="call reset"):
        raw.step(np.zeros(7))


def test_physics_preset_is_a_keyword_argument():
    # The fast preset's episodes differ from the default's but keep its control period; a wrong
    # name lists the presets.
    runs = {}
    for physics in ["default", "fast"]:
        env = gymnasium.make(IDS[0], physics=physics)
        obs, _ = env.reset(seed=2)
        times = []
        for _ in range(20):
            obs, _, _, _, info = env.step(np.zeros(7))
            times.append(info["time"])
        runs[physics] = (obs, times)
        env.close()
    assert np.allclose(runs["default"][1], runs["fast"][1])
    assert not np.array_equal(runs["default"][0], runs["fast"][0])
    with pytest.raises(ValueError, match="filtered"):
        gymnasium.make(IDS[0], physics="quick")


def test_telemanip_nested_settings_are_keyword_arguments():
    env = gymnasium.make(IDS[2], network={"mean_delay": 0.0, "jitter": 0.0, "loss": 0.0}, privileged=True)
    obs, _ = env.reset(seed=1)
    for _ in range(5):
        obs, _, _, _, info = env.step(np.zeros(16))
    assert info["packet_loss"] == 0.0 and info["mean_delay"] == 0.0
    # Without delay the newest packet received is the glove as it reads now.
    assert np.array_equal(obs[34:45], obs[50:61])
    with pytest.raises(ValueError, match="delay_ms"):
        gymnasium.make(IDS[2], network={"delay_ms": 5})


def test_installed_package_is_self_contained():
    """The scene ships in the package and libmujoco comes from the `mujoco` wheel, not the checkout."""
    from pathlib import Path

    from hrigym import _config, _native

    package = Path(_native.__file__).resolve().parent
    scene = Path(_config.default_scene()).resolve()
    assert scene.is_file() and package in scene.parents, scene
    gymnasium.make(IDS[2]).reset(seed=0)
    maps = Path("/proc/self/maps").read_text().splitlines()
    loaded = {line.split()[-1] for line in maps if "libmujoco" in line}
    wheel = (package.parent / "mujoco").resolve()
    assert loaded and all(wheel in Path(p).resolve().parents for p in loaded), loaded


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


def test_envs_work_and_drop_on_other_threads_without_leaks():
    import gc
    import threading

    def in_thread(fn):
        out, err = [], []

        def run():
            try:
                out.append(fn())
            except BaseException as e:  # noqa: BLE001 (the test reports any failure)
                err.append(e)

        t = threading.Thread(target=run)
        t.start()
        t.join()
        assert not err, err
        return out[0]

    env = gymnasium.make("hrigym/HandoverR2H-v0", render_mode="rgb_array", width=64, height=48)
    first = env.reset(seed=4)[0]
    # reset, step and render from a worker thread: no PanicException, the same trajectory.
    obs = in_thread(lambda: env.reset(seed=4)[0])
    assert np.array_equal(obs, first)
    in_thread(lambda: env.step(env.action_space.sample()))
    assert in_thread(env.render).shape == (48, 64, 3)
    assert env.render().shape == (48, 64, 3)
    vec = gymnasium.make_vec("hrigym/HandoverR2H-v0", num_envs=2, vectorization_mode="vector_entry_point")
    in_thread(lambda: vec.reset(seed=1))
    in_thread(lambda: vec.step(vec.action_space.sample()))
    # Envs dropped on another thread free their memory.
    def make_and_drop_elsewhere():
        e = gymnasium.make("hrigym/HandoverH2R-v0")
        e.reset(seed=0)
        box = [e]
        del e
        in_thread(lambda: box.clear())
        gc.collect()

    for _ in range(5):
        make_and_drop_elsewhere()
    before = _rss_mb()
    for _ in range(40):
        make_and_drop_elsewhere()
    grown = _rss_mb() - before
    assert grown < 20, f"40 envs dropped on other threads grew RSS by {grown:.1f} MB"


def test_threads_share_one_env_and_render_without_growing_memory():
    import threading

    env = gymnasium.make("hrigym/HandoverR2H-v0", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    # gymnasium's PassiveEnvChecker runs its first-step checks unlocked (two threads in its
    # data-reuse check unpack a None it cleared), so they run here, before the threads start.
    env.step(np.zeros(7))
    env.step(np.zeros(7))
    errors: list[BaseException] = []

    def hammer(k: int) -> None:
        try:
            for i in range(15):
                if i % 5 == 0:
                    env.reset(seed=k * 100 + i)
                else:
                    env.step(np.zeros(7))
        except BaseException as e:  # noqa: BLE001 (the test reports any failure)
            errors.append(e)

    threads = [threading.Thread(target=hammer, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    # Calls from 4 threads are serialised, not refused ("Already borrowed").
    assert not errors, errors[:3]

    def render_once(out: list) -> None:
        out.append(env.render().shape)

    def short_lived_renders(n: int) -> None:
        for _ in range(n):
            shapes: list = []
            t = threading.Thread(target=render_once, args=(shapes,))
            t.start()
            t.join()
            assert shapes == [(48, 64, 3)]

    short_lived_renders(3)
    before = _rss_mb()
    short_lived_renders(20)
    grown = _rss_mb() - before
    # One EGL context per env, whichever thread renders: 20 threads once grew RSS by ~1.4 GB.
    assert grown < 60, f"20 short-lived rendering threads grew RSS by {grown:.1f} MB"


def test_calls_after_close_raise_and_sizes_are_bounded():
    env = gymnasium.make("hrigym/HandoverR2H-v0", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    env.close()
    env.close()  # twice is allowed
    for call in (lambda: env.step(np.zeros(7)), lambda: env.reset(seed=0), env.render):
        with pytest.raises(RuntimeError, match="closed"):
            call()
    vec = gymnasium.make_vec("hrigym/HandoverR2H-v0", num_envs=2, vectorization_mode="vector_entry_point")
    vec.reset(seed=0)
    vec.close()
    with pytest.raises(RuntimeError, match="closed"):
        vec.step(np.zeros((2, 7)))
    with pytest.raises(ValueError, match="num_envs"):
        gymnasium.make_vec("hrigym/HandoverR2H-v0", num_envs=10**6, vectorization_mode="vector_entry_point")
    # A NaN in a nested config is named by its path (JSON has no NaN; it was a position before).
    with pytest.raises(ValueError, match="goal_jitter must be a finite number"):
        gymnasium.make("hrigym/HandoverH2R-v0", goal_jitter=float("nan"))
    # A field of the wrong type is named by the Rust side too.
    with pytest.raises(ValueError, match="goal_jitter"):
        gymnasium.make("hrigym/HandoverH2R-v0", goal_jitter="wide")


def test_python_edges_get_one_validation_path_and_clear_errors():
    env = gymnasium.make("hrigym/HandoverR2H-v0")
    env.reset(seed=0)
    vec = gymnasium.make_vec("hrigym/HandoverR2H-v0", num_envs=2, vectorization_mode="vector_entry_point")
    vec.reset(seed=0)
    good = np.zeros((2, 7))
    for bad in (np.full((2, 7), "0.5"), np.zeros((2, 7), dtype=bool), np.zeros((2, 7), dtype=complex), np.array([[object()] * 7] * 2)):
        with pytest.raises(ValueError, match="real number type"):
            vec.step(bad)
        with pytest.raises(ValueError, match="real number type"):
            env.step(bad[0])
    nan = good.copy()
    nan[1, 3] = np.nan
    with pytest.raises(ValueError, match="env 1: element 3 is NaN"):
        vec.step(nan)
    # Per-env seeds: a list seeds each env, as Gymnasium's vector API says.
    a = vec.reset(seed=[5, 9])[0]
    single = gymnasium.make("hrigym/HandoverR2H-v0")
    assert np.array_equal(a[1], single.reset(seed=9)[0])
    assert np.array_equal(a[0], single.reset(seed=5)[0])
    with pytest.raises(ValueError, match="one seed per env"):
        vec.reset(seed=[1])
    with pytest.raises(ValueError, match="overflow|64-bit"):
        vec.reset(seed=2**64 - 1)
    with pytest.raises(ValueError, match="64-bit"):
        env.reset(seed=2**70)
    with pytest.raises(ValueError, match="unknown key"):
        env.reset(seed=0, options={"difficulty": 3})
    with pytest.raises(ValueError, match="unknown key"):
        vec.reset(seed=0, options={"x": 1})
    for kwargs, needle in [
        ({"render_mode": "rgb_array", "width": -5}, "width must be a positive integer"),
        ({"time_limit": float("nan")}, "time_limit must be a finite positive"),
        ({"render_mode": "rgb_array", "camera": "ceiling"}, "unknown camera 'ceiling'"),
        ({"render_mode": "rgb_array", "width": 100000}, "image size"),
    ]:
        with pytest.raises(ValueError, match=needle):
            gymnasium.make("hrigym/HandoverR2H-v0", **kwargs)
    with pytest.raises(ValueError, match="num_envs must be a positive integer"):
        gymnasium.make_vec("hrigym/HandoverR2H-v0", num_envs=-1, vectorization_mode="vector_entry_point")


@pytest.mark.parametrize("opens", [0, 1])
def test_vector_infos_batch_keys_some_envs_did_not_report(opens):
    """An env that drops its cube resets a step before the other: the reset step has no
    `closest_handover` yet, the other env has one. Both orders are batched, with the mask saying who
    reported it (this raised KeyError with env 1 resetting, and lost the key with env 0)."""
    from hrigym.vector import HrigymVectorEnv

    vec = HrigymVectorEnv(num_envs=2, task="handover-r2h", closure="latched")
    vec.reset(seed=[3, 4])
    act = np.zeros(vec.action_space.shape)
    act[opens, -1] = -1.0  # the latched closure element: open the hand on the cube
    for _ in range(200):
        _, _, term, trunc, info = vec.step(act)
        if term[opens] or trunc[opens]:
            break
    assert term[opens] and not (term[1 - opens] or trunc[1 - opens]), "the opened hand drops its cube first"
    _, _, _, _, info = vec.step(act)
    mask = info["_closest_handover"]
    assert mask.dtype == np.bool_ and not mask[opens] and mask[1 - opens]
    assert info["closest_handover"][opens] == 0.0 and info["closest_handover"][1 - opens] > 0.0
    assert info["_success"].all() and info["success"].dtype == np.bool_


def test_batch_infos_fills_what_an_env_did_not_report():
    from hrigym.vector import batch_infos

    info = batch_infos([{"failure": "drop"}, {"failure": None, "jerk": 2.5, "success": True}], 2)
    assert list(info["_jerk"]) == [False, True] and list(info["jerk"]) == [0.0, 2.5]
    assert info["jerk"].dtype == np.float64 and info["success"].dtype == np.bool_
    assert info["failure"].dtype == object and list(info["failure"]) == ["drop", None]
    assert info["_failure"].all()
    with pytest.raises(ValueError, match=r"one dict per env \(3\), got 2"):
        batch_infos([{}, {}], 3)


@pytest.mark.parametrize("task", ["handover-h2r", "handover-r2h", "telemanip"])
def test_vector_autoreset_is_next_step_and_infos_are_batched(task):
    from hrigym.vector import HrigymVectorEnv

    vec = HrigymVectorEnv(num_envs=2, task=task, max_episode_steps=4)
    obs0, _ = vec.reset(seed=[3, 4])
    zeros = np.zeros(vec.action_space.shape)
    for step in range(4):
        obs, rew, term, trunc, info = vec.step(zeros)
        for k in ("success", "time", "jerk"):
            assert info[k].shape == (2,) and info[f"_{k}"].dtype == np.bool_ and info[f"_{k}"].all()
    assert trunc.all() and not term.any(), "the 4th step truncates both"
    final = obs.copy()
    # The next step resets: reward 0, flags false, its action ignored, the first observation.
    big = np.ones(vec.action_space.shape)
    obs, rew, term, trunc, info = vec.step(big)
    assert (rew == 0).all() and not term.any() and not trunc.any()
    fresh = HrigymVectorEnv(num_envs=2, task=task, max_episode_steps=4)
    fresh.reset(seed=[3, 4])
    for _ in range(4):
        fresh.step(zeros)
    obs_b, *_ = fresh.step(zeros)
    assert np.array_equal(obs, obs_b), "the autoreset step ignores its action"
    assert not np.array_equal(obs, final)
