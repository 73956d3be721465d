"""Recorded demonstrations as a LeRobotDataset (lerobot's own format, read by its tools).

`DemoWriter` creates the dataset with lerobot's API (`LeRobotDataset.create`, `add_frame`,
`save_episode`, `finalize`), frames at the control rate, images stored as PNG frames (no video
codec needed). A folder that already holds a dataset is refused: a recording never overwrites
what was recorded before.
"""

from __future__ import annotations

from pathlib import Path

from .features import features
from .lerobot_env import PolicyError, quiet, require

ROBOT_TYPE = "fleet_sim_arm"


class DemoWriter:
    def __init__(self, out: Path, fps: int, repo_id: str, cameras: tuple[str, ...] = (),
                 height: int = 0, width: int = 0) -> None:
        require()
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        out = Path(out)
        if out.exists() and any(out.iterdir()):
            raise PolicyError(f"{out} is not empty: give a new folder for the dataset")
        if out.exists():
            out.rmdir()  # lerobot creates the folder itself
        self.dataset = LeRobotDataset.create(
            repo_id=repo_id, fps=fps, features=features(cameras, height, width), root=out,
            robot_type=ROBOT_TYPE, use_videos=False, video_backend="pyav",
            image_writer_threads=2 if cameras else 0)
        self.episodes = 0

    def add_episode(self, rows: list[dict]) -> None:
        quiet()
        for row in rows:
            self.dataset.add_frame(row)
        self.dataset.save_episode()
        self.episodes += 1

    def close(self) -> None:
        self.dataset.finalize()

    def __enter__(self) -> DemoWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
