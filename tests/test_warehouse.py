"""Seed 001's warehouse grid world: Gymnasium API, MDP semantics, BFS, layouts, bad input, Q-learning."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from controllers.errors import ConfigError
from marl.value_iteration import value_iteration
from robots.warehouse import (
    AISLE,
    DEFAULT_MAP,
    GOAL,
    KIND_NAMES,
    SHELF,
    GridMap,
    WarehouseConfig,
    WarehouseEnv,
    default_map,
    free_cells,
    generate_layout,
    parse_map,
    render_ascii,
    shortest_path,
    shortest_path_length,
)
from robots.warehouse.layout import independent_loops
from robots.warehouse.model import transition_tables

UP, RIGHT, DOWN, LEFT = range(4)

# Goal (0, 2); the ring of aisles round (1, 1) gives two equally short ways from (2, 0).
TINY = """
..G##
.#.#.
.....
##.##
#...#
"""
TINY_DISTANCES = [
    [2, 1, 0, -1, -1],
    [3, -1, 1, -1, 5],
    [4, 3, 2, 3, 4],
    [-1, -1, 3, -1, -1],
    [-1, 5, 4, 5, -1],
]


def tiny_env(**overrides) -> WarehouseEnv:
    return WarehouseEnv(WarehouseConfig(map=TINY, rows=5, cols=5), **overrides)


def edit(text: str, row: int, col: int, char: str) -> str:
    """``text`` with the cell (row, col) replaced by ``char``."""
    lines = text.strip().splitlines()
    lines[row] = lines[row][:col] + char + lines[row][col + 1 :]
    return "\n".join(lines)


def aisle_edges(grid: GridMap) -> int:
    """Pairs of 4-neighbouring non-shelf cells: one fewer than the cells exactly when the network is a tree."""
    free = grid.cells != SHELF
    return int((free[1:] & free[:-1]).sum() + (free[:, 1:] & free[:, :-1]).sum())


def non_shelf_cells(grid: GridMap) -> int:
    return int((grid.cells != SHELF).sum())


# --- Gymnasium API --------------------------------------------------------------------------------


@pytest.mark.filterwarnings("ignore:.*Not able to test alternative render modes")
def test_gymnasium_api():
    check_env(WarehouseEnv())
    env = WarehouseEnv()
    assert env.observation_space.n == 26 * 26 == 676 and env.action_space.n == 4
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs) and obs == info["cell"][0] * 26 + info["cell"][1]
    assert KIND_NAMES[info["kind"]] == "aisle" and info["steps"] == 0
    assert not info["reached_goal"] and not info["hit_shelf"]


def test_registered_id_and_ansi_render():
    import gymnasium as gym

    env = gym.make("tmarl/Warehouse-v0", render_mode="ansi")
    env.reset(options={"start": (13, 15)})
    frame = env.render().splitlines()
    assert len(frame) == 26 and frame[13][15] == "A" and frame[0][13] == "G"


def test_same_seed_same_start_and_other_seeds_others():
    env = WarehouseEnv()
    starts = [env.reset(seed=seed)[1]["cell"] for seed in (3, 3, 4, 5, 6, 7)]
    assert starts[0] == starts[1]
    assert len(set(starts)) > 2
    assert all(env.grid.kind(cell) == AISLE for cell in starts)


# --- MDP semantics --------------------------------------------------------------------------------


def test_shelf_goal_and_aisle_moves():
    env = WarehouseEnv()
    env.reset(options={"start": (13, 15)})
    obs, reward, terminated, truncated, info = env.step(LEFT)
    assert (obs, reward, terminated, truncated) == (13 * 26 + 14, -1.0, False, False)
    assert info["cell"] == (13, 14) and KIND_NAMES[info["kind"]] == "aisle" and info["steps"] == 1
    obs, reward, terminated, truncated, info = env.step(UP)  # (12, 14): an end rack
    assert (obs, reward, terminated, truncated) == (12 * 26 + 14, -100.0, True, False)
    assert info["hit_shelf"] and KIND_NAMES[info["kind"]] == "shelf" and not info["reached_goal"]
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(UP)

    env.reset(options={"start": (1, 13)})
    obs, reward, terminated, truncated, info = env.step(UP)
    assert (obs, reward, terminated, truncated) == (13, 100.0, True, False)
    assert info["reached_goal"] and KIND_NAMES[info["kind"]] == "goal" and info["goal_distance"] == 0


def test_rewards_come_from_the_config():
    env = WarehouseEnv(shelf_reward=-7.0, aisle_reward=-0.5, goal_reward=3.0)
    env.reset(options={"start": (1, 12)})
    assert env.step(RIGHT)[1] == -0.5
    assert env.step(UP)[1] == 3.0
    env.reset(options={"start": (1, 12)})
    assert env.step(DOWN)[1] == -7.0


def test_moving_off_the_grid_stays_put_like_a_free_move():
    env = tiny_env()
    obs, _ = env.reset(options={"start": (0, 0)})
    for action in (UP, LEFT):
        new_obs, reward, terminated, truncated, info = env.step(action)
        assert (new_obs, reward, terminated, truncated) == (obs, -1.0, False, False)
        assert info["cell"] == (0, 0) and info["off_grid"]
    env.reset(options={"start": (1, 4)})
    assert env.step(RIGHT)[4]["cell"] == (1, 4)


def test_truncation_at_max_steps():
    env = tiny_env(max_steps=3)
    env.reset(options={"start": (2, 0)})
    results = [env.step(action) for action in (LEFT, RIGHT, LEFT)]  # off the grid, to (2, 1), back
    assert [r[3] for r in results] == [False, False, True] and not any(r[2] for r in results)
    assert results[-1][4]["steps"] == 3 and results[-1][4]["cell"] == (2, 0)
    with pytest.raises(RuntimeError):
        env.step(UP)


@pytest.mark.parametrize("action", [4, -1, 1.5, "up", None, True, np.array([1])])
def test_bad_action(action):
    env = WarehouseEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError) as caught:
        env.step(action)
    message = str(caught.value)
    assert message.startswith("action: must be an integer in [0, 3] (0 up, 1 right, 2 down, 3 left), got ")
    assert "\n" not in message


@pytest.mark.parametrize("action", [np.int64(1), np.array(1), 1])
def test_numpy_actions(action):
    env = WarehouseEnv()
    env.reset(options={"start": (13, 15)})
    assert env.step(action)[4]["cell"] == (13, 16)


def test_fixed_start_and_start_override():
    env = WarehouseEnv(start=[24, 15])
    assert env.reset(seed=1)[1]["cell"] == (24, 15)
    assert env.reset(seed=2, options={"start": (13, 15)})[1]["cell"] == (13, 15)
    assert env.reset()[1]["cell"] == (24, 15)


@pytest.mark.parametrize(
    ("start", "problem"),
    [((0, 0), "(0, 0) is a shelf"), ((0, 13), "is the goal"), ((26, 3), "row in [0, 25]"), ((1,), "pair")],
)
def test_bad_start(start, problem):
    env = WarehouseEnv()
    with pytest.raises(ValueError, match="^start: ") as caught:
        env.reset(options={"start": start})
    assert problem in str(caught.value)
    with pytest.raises(ConfigError) as caught:
        WarehouseEnv(start=list(start))
    assert caught.value.key == "start" and problem in caught.value.problem


def test_bad_options_and_config():
    with pytest.raises(ValueError, match="^options: unknown key"):
        WarehouseEnv().reset(options={"goal": (0, 1)})
    for key, value in [("max_steps", 0), ("rows", 0), ("aisle_reward", float("nan")), ("render_mode", "human")]:
        with pytest.raises(ConfigError) as caught:
            WarehouseEnv(**{key: value})
        assert caught.value.key == key
    with pytest.raises(ConfigError, match="^map: the default layout is 26 x 26"):
        WarehouseEnv(rows=5, cols=5)


# --- BFS ------------------------------------------------------------------------------------------


def test_bfs_on_a_hand_made_map():
    grid = parse_map(TINY, rows=5, cols=5)
    assert grid.goal == (0, 2)
    np.testing.assert_array_equal(grid.distances, TINY_DISTANCES)
    assert shortest_path_length(grid, (4, 1)) == 5
    assert shortest_path(grid, (4, 1)) == [(4, 1), (4, 2), (3, 2), (2, 2), (1, 2), (0, 2)]
    assert shortest_path(grid, (2, 0)) == [(2, 0), (1, 0), (0, 0), (0, 1), (0, 2)]  # up before right on a tie
    assert shortest_path(grid, (0, 2)) == [(0, 2)] and shortest_path_length(grid, (0, 2)) == 0
    with pytest.raises(ValueError, match="^start: .*shelf"):
        shortest_path(grid, (1, 1))


@pytest.mark.parametrize("layout", ["default", "generated"])
def test_every_shortest_path_is_contiguous_and_as_long_as_its_distance(layout):
    grid = default_map() if layout == "default" else parse_map(generate_layout(11))
    for start in free_cells(grid):
        path = shortest_path(grid, start)
        assert path[0] == start and path[-1] == grid.goal
        assert len(path) == shortest_path_length(grid, start) + 1 == grid.distances[start] + 1
        assert all(abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 for a, b in zip(path, path[1:]))
        assert all(grid.kind(cell) == AISLE for cell in path[:-1])


# --- layouts --------------------------------------------------------------------------------------


def test_default_layout():
    grid = default_map()
    assert grid.rows == grid.cols == 26 and grid.goal == (0, 13) and grid.kind((0, 13)) == GOAL
    assert grid.kind((13, 15)) == AISLE and grid.kind((24, 15)) == AISLE
    assert len(free_cells(grid)) == 240 and int(grid.distances.max()) == 36
    assert shortest_path_length(grid, (13, 15)) == 15 and shortest_path_length(grid, (24, 15)) == 26
    assert aisle_edges(grid) > non_shelf_cells(grid) - 1 + 10  # loops round the rack blocks, not a tree
    assert grid.to_text() == DEFAULT_MAP and parse_map(f"\n  {DEFAULT_MAP}\n\n") == grid


def test_render_ascii_draws_the_path():
    grid = parse_map(TINY, rows=5, cols=5)
    assert render_ascii(grid) == TINY.strip()
    drawn = render_ascii(grid, shortest_path(grid, (4, 1))).splitlines()
    assert drawn == ["..G##", ".#*#.", "..*..", "##*##", "#S*.#"]
    with pytest.raises(ValueError, match="^path: "):
        render_ascii(grid, [(5, 0)])


BAD_MAPS = [
    (edit(DEFAULT_MAP, 3, 25, ""), "map: row 3 has 25 cells, every row needs 26"),
    ("\n".join(line[:25] for line in DEFAULT_MAP.splitlines()[:25]), "map: is 25 x 25 cells, needs 26 x 26"),
    ("\n".join(DEFAULT_MAP.splitlines()[:25]), "map: is 25 x 26 cells, needs 26 x 26"),
    (edit(DEFAULT_MAP, 5, 4, "x"), "map: row 5, column 4 has 'x'; allowed are '#' shelf, '.' aisle, 'G' goal"),
    (edit(DEFAULT_MAP, 0, 13, "#"), "map: has no goal cell 'G'; exactly one is needed"),
    (edit(DEFAULT_MAP, 24, 3, "G"), "map: has 2 goal cells 'G', at (0, 13), (24, 3); exactly one is allowed"),
    (edit(DEFAULT_MAP, 1, 13, "#"), "map: free cell (1, 1) cannot reach the goal (0, 13) through free cells"),
    ("", "map: is empty"),
    (3, "map: must be the layout as text"),
]


@pytest.mark.parametrize(("text", "message"), BAD_MAPS)
def test_bad_maps(text, message):
    with pytest.raises(ConfigError) as caught:
        parse_map(text)
    assert caught.value.key == "map" and str(caught.value).startswith(message) and "\n" not in str(caught.value)
    with pytest.raises(ConfigError, match="^map: "):
        WarehouseEnv(map=text)


def test_an_enclosed_aisle_cell_is_refused_and_named():
    walled = edit(edit(TINY, 4, 1, "#"), 4, 2, "#")  # (4, 3) is left on its own
    with pytest.raises(ConfigError, match=r"^map: free cell \(4, 3\) cannot reach the goal \(0, 2\)"):
        parse_map(walled, rows=5, cols=5)
    with pytest.raises(ConfigError, match="no free aisle cell"):
        parse_map("G#\n##", rows=2, cols=2)
    with pytest.raises(ConfigError, match="^map: row 1 has 3 cells, every row needs 2"):
        parse_map("G.\n...", rows=2, cols=2)


def test_generated_layouts_have_loops_by_default_and_trees_on_request():
    texts = [generate_layout(seed) for seed in range(6)]
    assert len(set(texts)) == 6 and generate_layout(2) == texts[2]
    for text in texts:
        grid = parse_map(text)
        assert grid.goal[0] == 0 and len(free_cells(grid)) > 50
        assert aisle_edges(grid) > non_shelf_cells(grid) - 1  # loop_prob 0.5: some pick aisles run through
        tree = parse_map(generate_layout(texts.index(text), loop_prob=0.0))
        assert aisle_edges(tree) == non_shelf_cells(tree) - 1
    small = parse_map(generate_layout(np.random.default_rng(0), rows=12, cols=15, goal_col=4), rows=12, cols=15)
    assert small.goal == (0, 4)
    loopy = parse_map(generate_layout(1, loop_prob=1.0))
    assert aisle_edges(loopy) > non_shelf_cells(loopy) - 1
    with pytest.raises(ConfigError) as caught:
        generate_layout(0, rows=3)
    assert caught.value.key == "rows"


def test_a_map_can_be_a_text_file(tmp_path):
    path = tmp_path / "five.txt"
    path.write_text(TINY)
    assert WarehouseEnv(map=str(path), rows=5, cols=5).grid == parse_map(TINY, rows=5, cols=5)
    with pytest.raises(ConfigError, match="^map: no map file at"):
        WarehouseEnv(map=str(tmp_path / "missing.txt"))


# --- seed 001's Q-learning finds the shortest paths -----------------------------------------------


def transitions(env: WarehouseEnv) -> dict[int, list[tuple[int, float, bool]]]:
    """(next state, reward, terminated) for every aisle state and action, read off the env itself."""
    table = {}
    for cell in env.free_cells:
        state = env.grid.index(cell)
        table[state] = []
        for action in range(4):
            env.reset(options={"start": cell})
            next_state, reward, terminated, _, _ = env.step(action)
            table[state].append((int(next_state), reward, terminated))
    return table


def q_learning(env: WarehouseEnv, seed: int, episodes: int = 10_000, init_q: float = 0.0) -> list[list[float]]:
    """Seed 001's tabular Q-learning: lr 0.9, gamma 0.9, the best action 90% of the time, random free starts;
    Q starts at ``init_q`` (0 in the seed, the goal's 100 in the tuned config)."""
    lr, gamma, greedy = 0.9, 0.9, 0.9
    table = transitions(env)
    starts = list(table)
    q = [[init_q] * 4 for _ in range(env.observation_space.n)]
    rng = np.random.default_rng(seed)
    for _ in range(episodes):
        state, done, steps = starts[rng.integers(len(starts))], False, 0
        while not done and steps < env.config.max_steps:
            values = q[state]
            action = values.index(max(values)) if rng.random() < greedy else int(rng.integers(4))
            next_state, reward, done = table[state][action]
            values[action] += lr * (reward + (0.0 if done else gamma * max(q[next_state])) - values[action])
            state, steps = next_state, steps + 1
    return q


def greedy_path_length(env: WarehouseEnv, q: list[list[float]], start: tuple[int, int]) -> int | None:
    """Moves the greedy policy takes from ``start`` to the goal; None if it hits a shelf or wanders off."""
    env.reset(options={"start": start})
    for steps in range(1, 200):
        state = env.grid.index(env.cell)
        _, _, terminated, _, info = env.step(q[state].index(max(q[state])))
        if terminated:
            return steps if info["reached_goal"] else None
    return None


@pytest.mark.parametrize(
    ("layout", "seed", "init_q"),
    [("default", 0, 100.0), ("default", 1, 100.0), ("generated with loops", 0, 100.0), ("generated tree", 0, 0.0)],
)
def test_q_learning_greedy_paths_are_shortest_paths(layout, seed, init_q):
    """The seed's settings find every shortest path on a tree; on maps with loops, optimistic initial values do."""
    maps = {
        "default": None,
        "generated with loops": generate_layout(5),
        "generated tree": generate_layout(5, loop_prob=0),
    }
    env = WarehouseEnv(map=maps[layout])
    q = q_learning(env, seed, init_q=init_q)
    wrong = {
        start: (greedy_path_length(env, q, start), shortest_path_length(env.grid, start))
        for start in env.free_cells
        if greedy_path_length(env, q, start) != shortest_path_length(env.grid, start)
    }
    assert not wrong, f"greedy vs shortest path lengths: {wrong}"


LOOP = """
###G###
#.....#
#.###.#
#.....#
#######
"""


def test_on_a_map_with_a_loop_the_greedy_path_takes_the_shorter_way_round():
    """From (3, 4) the goal is 6 moves round the right of the rack and 8 round the left."""
    env = WarehouseEnv(map=LOOP, rows=5, cols=7)
    assert shortest_path_length(env.grid, (3, 4)) == 6
    for seed in range(3):
        q = q_learning(env, seed, episodes=500, init_q=100.0)
        env.reset(options={"start": (3, 4)})
        cells = [(3, 4)]
        for _ in range(20):
            state = env.grid.index(env.cell)
            _, _, terminated, _, info = env.step(q[state].index(max(q[state])))
            cells.append(tuple(info["cell"]))
            if terminated:
                break
        assert info["reached_goal"] and len(cells) - 1 == 6 and (2, 5) in cells, (seed, cells)


# --- the model as tables, and value iteration on it -------------------------------------------------


@pytest.mark.parametrize("text", [None, LOOP, generate_layout(4)])
def test_transition_tables_match_the_env_step_for_step(text):
    config = WarehouseConfig(map=text, rows=5 if text == LOOP else 26, cols=7 if text == LOOP else 26)
    env = WarehouseEnv(config)
    tables = transition_tables(config)
    for state, steps in transitions(env).items():
        for action, (next_state, reward, terminated) in enumerate(steps):
            got = (int(tables.next_state[state, action]), float(tables.reward[state, action]))
            assert got == (next_state, reward) and tables.terminal[next_state] == terminated, (state, action)


def test_value_iteration_gives_every_shortest_path_and_refuses_bad_gamma():
    for config in (
        WarehouseConfig(),
        WarehouseConfig(map=LOOP, rows=5, cols=7),
        WarehouseConfig(map=generate_layout(8)),
    ):
        env = WarehouseEnv(config)
        tables = transition_tables(config)
        result = value_iteration(tables.next_state, tables.reward, tables.terminal, gamma=0.9)
        assert result.converged
        q = result.q.tolist()
        assert all(greedy_path_length(env, q, s) == shortest_path_length(env.grid, s) for s in env.free_cells)
    with pytest.raises(ValueError, match="gamma: must be in"):
        value_iteration(tables.next_state, tables.reward, tables.terminal, gamma=1.0)


def test_independent_loops_counts_the_cycles():
    assert independent_loops(parse_map(LOOP, rows=5, cols=7)) == 1
    assert independent_loops(parse_map(TINY, rows=5, cols=5)) == 1
    assert independent_loops(parse_map(generate_layout(3, loop_prob=0.0))) == 0
    assert independent_loops(default_map()) == 14
