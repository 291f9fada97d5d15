"""A short expert episode per task setting, scoring and determinism."""

import numpy as np
import pytest

from tests.helpers import start_episode
from tfs_cli.sim.cell import Cell
from tfs_cli.sim.episode import Recorder
from tfs_cli.sim.loop import EpisodeLoop
from tfs_cli.sim.registry import make_task
from tfs_cli.sim.tasks.spec import load_task_spec, sample, task_names

SETTINGS = ("wiping", "swiping", "adjustment", "locking", "insertion", "wiping_p", "swiping_p", "adjustment_p")


@pytest.fixture(scope="module")
def episodes(sim_cfg):
    """One recorded expert episode (seed 1, no RGB) per shipped task setting."""
    return {name: Recorder(load_task_spec(name), sim_cfg, rgb=False).record(1) for name in task_names()}


def test_every_setting_is_shipped():
    assert set(task_names()) == {"wiping", "wiping_p", "swiping", "swiping_p", "locking", "primitives", "insertion",
                                 "adjustment", "adjustment_p"}


@pytest.mark.parametrize("name", ["wiping", "wiping_p", "swiping", "swiping_p", "locking", "primitives", "insertion",
                                  "adjustment", "adjustment_p"])
def test_expert_episode_completes(episodes, name):
    episode = episodes[name]
    attrs = episode.attrs
    assert attrs["success"] and attrs["score"] == 1.0 and attrs["expert_finished"]
    progress = episode.arrays["privileged/progress"]
    assert progress[0] == 0.0 and progress[-1] == 1.0
    if name != "primitives":                       # the primitives' contact fraction may dip
        assert np.all(np.diff(progress) >= 0)
    if name in ("locking", "adjustment", "adjustment_p"):
        stages = episode.arrays["privileged/stage"]
        assert attrs["stage"] == 2 and stages[0] == 0 and 1 in stages     # 50% before 100%
        assert 0.5 in episode.arrays["privileged/progress"]
    if name == "primitives":
        assert attrs["primitive"] in ("press", "twist", "slide")
    assert episode.arrays["obs/wrench"].shape[0] == 4 * episode.frames
    if name.endswith("_p"):
        (event,) = attrs["events"]
        assert event["type"] == {"wiping_p": "height", "swiping_p": "angle", "adjustment_p": "pose"}[name]
        assert 0.0 < event["time"] < attrs["duration_s"] and event["recovery_time"] is not None
        low, high = {"wiping_p": (0.01, 0.03), "swiping_p": (5.0, 15.0), "adjustment_p": (0.01, 0.02)}[name]
        assert low <= abs(event["magnitude"]) <= high
    else:
        assert attrs["events"] == []


def test_wiping_keeps_force_in_band_and_contacts_the_vase(sim_cfg):
    """The expert regulates force; the tactile field sees the held tool the whole time."""
    task, cell, loop = start_episode(sim_cfg, "wiping", 2)
    from tfs_cli.sim.registry import make_expert

    expert, forces, grip = make_expert(task, 30), [], []
    while not expert.done:
        task.before_frame(loop)
        frame = loop.observe()
        loop.advance(*expert.act(frame))
        task.after_frame(loop)
        grip.append(frame.tactile[..., 2].sum())
        if expert.phase == "sweep":
            forces.append(task.contact_force)
    lo, hi = task.params["scoring"]["force_band"]
    assert np.mean([lo <= f <= hi for f in forces[10:]]) > 0.95
    assert min(grip) > 50                    # the handle never leaves the pads


def test_a_wiped_bin_loses_its_mark_and_the_camera_sees_it(sim_cfg):
    """What is left to wipe is observable: mid-wipe the covered bins' marks have the vase's colour and the
    rest keep the dirt's, and the wrist image differs from the same state with every mark still dirty."""
    from tfs_cli.sim.registry import make_expert
    from tfs_cli.sim.sensors.camera import Camera
    from tfs_cli.sim.tasks.wiping import DIRT_RGBA, VASE_RGBA

    task, cell, loop = start_episode(sim_cfg, "wiping", 2)
    expert = make_expert(task, 30)
    while task.score < 0.5:
        task.before_frame(loop)
        loop.advance(*expert.act(loop.observe()))
        task.after_frame(loop)
    colours = cell.model.geom_rgba[task.marks]
    covered = task.coverage.covered
    assert 0 < covered.sum() < len(covered)
    assert np.allclose(colours[covered], VASE_RGBA) and np.allclose(colours[~covered], DIRT_RGBA)
    camera = Camera(cell, sim_cfg["camera"]["width"], sim_cfg["camera"]["height"])
    seen = camera.render().astype(int)
    cell.model.geom_rgba[task.marks] = DIRT_RGBA
    unwiped = camera.render().astype(int)
    assert np.abs(seen - unwiped).sum(axis=-1).astype(bool).sum() > 20     # pixels where a wiped mark was


def test_a_fixed_height_wipe_fails(sim_cfg):
    """Without force regulation the vase's curvature breaks the band: a straight, level sweep
    that presses correctly at the top of the arc misses most of the path."""
    task, cell, loop = start_episode(sim_cfg, "wiping", 0)
    top, rot = task.tool_pose(0.0, 0.006)    # about 4 N at the top with the sponge level
    half = task.half_angle
    for x in np.linspace(-1.0, 1.0, 240) * task.radius * np.sin(half):
        task.before_frame(loop)
        loop.observe()
        loop.advance(top + [x, 0.0, 0.0], rot, 0.0)
        task.after_frame(loop)
    assert task.score < 0.6


def test_same_seed_same_episode(sim_cfg):
    spec = load_task_spec("swiping")
    first = Recorder(spec, sim_cfg, rgb=True).record(5)
    again = Recorder(spec, sim_cfg, rgb=True).record(5)
    other = Recorder(spec, sim_cfg, rgb=False).record(6)
    for key in first.arrays:
        np.testing.assert_array_equal(first.arrays[key], again.arrays[key], err_msg=key)
    assert first.attrs["task_params"] == again.attrs["task_params"] != other.attrs["task_params"]


def test_randomisation_follows_the_yaml_ranges():
    spec = load_task_spec("wiping")
    radii = [sample(spec, np.random.default_rng(s))["vase"]["radius"] for s in range(50)]
    low, high = spec["vase"]["radius"]["uniform"]
    assert low <= min(radii) < max(radii) <= high


def test_user_task_yaml_overrides_a_shipped_one(tmp_path):
    path = tmp_path / "narrow.yaml"
    path.write_text("base: swiping\nreader:\n  slot_width: 0.003\n")
    spec = load_task_spec(str(path))
    assert spec["name"] == "narrow" and spec["reader"]["slot_width"] == 0.003 and spec["type"] == "swiping"
    with pytest.raises(Exception, match="unknown task key"):
        bad = tmp_path / "bad.yaml"
        bad.write_text("base: swiping\nreader:\n  colour: red\n")
        load_task_spec(str(bad))


def test_locking_needs_the_pins_over_the_entries(sim_cfg):
    """Pressed down 45 degrees off the entries, the pins land on the rim: stage 0, never locked."""
    task, cell, loop = start_episode(sim_cfg, "locking", 3)
    for lift in np.linspace(0.03, -0.004, 90):
        loop.observe()
        loop.advance(*task.bulb_pose(np.deg2rad(45.0), lift), 0.0)
        task.after_frame(loop)
    for twist in np.linspace(45.0, 140.0, 60):
        loop.observe()
        loop.advance(*task.bulb_pose(np.deg2rad(twist), -0.004), 0.0)
        task.after_frame(loop)
    assert task.stage == 0 and task.score == 0.0


@pytest.mark.parametrize("name", list(SETTINGS))
def test_the_expert_approaches_at_its_speed(episodes, sim_cfg, name):
    """Its demos close the gap to the objects over many frames, each action pointing at the goal,
    rather than in one jump: the first command is one speed step, and no action of the first
    second moves 1.5 cm sideways (the objects are 5-20 cm away)."""
    spec = load_task_spec(name)
    action = episodes[name].arrays["action"]
    per_frame = spec["expert"]["approach_speed"] / sim_cfg["rates"]["frame_hz"]
    assert np.linalg.norm(action[0, :3]) <= per_frame + 1e-6        # the first command: one speed step
    assert np.abs(action[:30, :2]).max() < 0.015    # the controller's lag behind a moving, turning target; no jump


def test_primitives_cover_all_three_and_label_them():
    spec = load_task_spec("primitives")
    drawn = {make_task(spec, seed).primitive for seed in range(30)}
    assert drawn == {"press", "twist", "slide"}


def _push_wire(sim_cfg, spec: dict, offset: float) -> tuple[bool, float]:
    """Move the wire over the hole (offset `offset` m in x), then push straight down until the
    wrist feels 2.5 N: (inserted, tip height above the rim in m)."""
    task = make_task(spec, 1)
    cell = Cell.build(sim_cfg, task.add_objects)
    task.bind(cell)
    loop = EpisodeLoop(cell, sim_cfg, seed=1)
    task.reset(loop)
    xy = task.rim()[:2] + np.array([offset, 0.0])
    start, (above, rot) = cell.tcp_pose()[0], task.tool_pose(xy, 0.01)
    for fraction in np.linspace(0.0, 1.0, 120):
        loop.observe()
        loop.advance(start + fraction * (above - start), rot, 0.0)
    for height in np.linspace(0.01, -0.02, 150):
        loop.observe()
        frame = loop.advance(*task.tool_pose(xy, height), 0.0)
        task.after_frame(loop)
        if -frame.wrench[:, 2].mean() > 2.5:               # a force-limited push
            break
    return task.inserted, float(task.tip()[2] - task.rim()[2])


def test_wire_insertion_is_contact_constrained(sim_cfg):
    """Straight down on the hole the wire goes in; 3.5 mm off, pressing to 2.5 N, it rests on the
    rim (it does not sink into the block) and the trial fails."""
    spec = load_task_spec("insertion")
    assert _push_wire(sim_cfg, spec, 0.0)[0]
    inserted, height = _push_wire(sim_cfg, spec, 0.0035)
    assert not inserted and height > 0.0                    # the tip stays above the rim


def test_the_chamfer_guides_the_wire_in(sim_cfg):
    """Parts as manufactured: 1.5 mm off (the wire's edge 1 mm over the rim, on the 1 mm lead-in)
    the chamfered rim turns the push into the hole; a sharp rim stops it."""
    spec = load_task_spec("insertion")
    assert spec["socket"]["chamfer"] == 0.001 and _push_wire(sim_cfg, spec, 0.0015)[0]
    spec["socket"]["chamfer"] = 0.0
    assert not _push_wire(sim_cfg, spec, 0.0015)[0]


def test_a_tilted_tube_does_not_go_in(sim_cfg):
    """Carried straight to the rack without the adjustment, the tilted tube jams on the rim."""
    task, cell, loop = start_episode(sim_cfg, "adjustment", 4)
    rim, yaw = task.rack_pose()
    assert abs(np.rad2deg(task.tilt())) >= 10.0
    for height in np.linspace(0.03, -0.02, 200):
        loop.observe()
        frame = loop.advance(*task.tcp_for_end(rim + np.array([0.0, 0.0, height])), 0.0)
        task.after_frame(loop)
        if -frame.wrench[:, 2].mean() > 5.0:
            break
    assert task.stage == 0 and not task.inserted()


def _in_wrist_view(cell, point: np.ndarray) -> tuple[float, float]:
    """Where `point` (3,) m projects in the wrist image: (u, v), both within ±0.5 when seen."""
    m, d = cell.model, cell.data
    camera = m.camera("gripper/wrist").id
    local = d.cam_xmat[camera].reshape(3, 3).T @ (point - d.cam_xpos[camera])
    focal = 0.5 / np.tan(np.deg2rad(m.cam_fovy[camera]) / 2)
    return local[0] / -local[2] * focal, local[1] / -local[2] * focal


@pytest.mark.parametrize("name", SETTINGS)
def test_the_start_pose_tells_nothing_of_the_objects(sim_cfg, name):
    """Task suite v2: every episode starts at the home pose plus the start jitter, wherever the
    objects stand; the objects move further than that between seeds, so a blind replay of one
    demo misses them, yet the wrist camera sees every object at frame 0."""
    spec = load_task_spec(name)
    home = np.array([0.40, 0.0, 0.33])
    low = home + [spec["start"][k]["uniform"][0] for k in ("dx", "dy", "dz")]
    high = home + [spec["start"][k]["uniform"][1] for k in ("dx", "dy", "dz")]
    objects = []
    for seed in range(6):
        task, cell, loop = start_episode(sim_cfg, name, seed)
        assert np.all(cell.tcp_pose()[0] >= low - 0.002) and np.all(cell.tcp_pose()[0] <= high + 0.002)
        poses = task.object_poses()
        targets = [poses[0, :3]] + ([poses[2, :3]] if name.startswith("adjustment") else [])   # + the fixture
        if name.startswith("wiping"):
            targets = [poses[0, :3] + [0.0, 0.0, task.radius]]                               # the vase's top
        for point in targets:
            u, v = _in_wrist_view(cell, point)
            assert abs(u) < 0.5 and abs(v) < 0.5, (seed, point, u, v)
        objects.append(poses[0, :2])
    assert np.ptp(np.array(objects), axis=0).max() > 0.03


@pytest.mark.parametrize("name", SETTINGS)
def test_the_expert_succeeds_and_holding_still_does_not(sim_cfg, name):
    """On two bench seeds (besides the recorded seed 1 above) the scripted expert succeeds and
    the zero reference (hold the pose) scores nothing: no setting is solved by standing still."""
    from tfs_cli.bench.expert import ExpertPolicy
    from tfs_cli.bench.rollout import run_trials
    from tfs_cli.methods.reference.runtime import ZeroPolicy

    trials, spec = [(0, 100000), (1, 100001)], load_task_spec(name)
    expert, zero = [], []
    run_trials(ExpertPolicy(sim_cfg["rates"]["frame_hz"]), spec, sim_cfg, trials, expert.append)
    run_trials(ZeroPolicy(), spec, sim_cfg, trials, zero.append)
    assert len(expert) == 2 and all(o.result.success for o in expert), [o.result for o in expert]
    assert len(zero) == 2 and all(o.result.score == 0.0 and not o.result.success for o in zero)
