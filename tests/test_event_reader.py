"""The report's event-file reader against TensorBoard's own: the same CRCs, the same scalars as EventAccumulator on a
file PyTorch's SummaryWriter wrote (both scalar forms, a tag logged twice at one step), and damage found."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sb3_olpomdp.harness.report.event_reader import masked_crc32c, read_run_scalars, records


def test_masked_crc_is_tensorflows() -> None:
    from tensorboard.compat.tensorflow_stub.pywrap_tensorflow import masked_crc32c as reference

    rng = np.random.default_rng(0)
    for size in (0, 1, 8, 13, 100, 4097):
        data = rng.integers(0, 256, size=size, dtype=np.uint8).tobytes()
        assert masked_crc32c(data) == reference(data)


@pytest.fixture
def run_dir(tmp_path: Path) -> Path:
    from tensorboard.compat.proto import summary_pb2
    from tensorboard.util import tensor_util
    from torch.utils.tensorboard import SummaryWriter

    writer = SummaryWriter(log_dir=str(tmp_path / "tb_1"))
    for step in range(0, 50, 10):
        writer.add_scalar("eval/mean_reward", -100.0 + step, step)
        writer.add_scalar("eval/std_reward", 1.0, step)
        writer.add_scalar("train/loss", 0.5, step)
    writer.add_scalar("eval/mean_reward", 7.25, 40)  # logged twice at step 40: the later one counts
    writer.add_scalar("eval/mean_reward", 0.0, 50)
    tensor = tensor_util.make_tensor_proto(np.float32(3.5))  # the TF2 form: a scalar tensor, not simple_value
    value = summary_pb2.Summary.Value(tag="eval/std_reward", tensor=tensor)
    writer.file_writer.add_summary(summary_pb2.Summary(value=[value]), 50)
    writer.close()
    return tmp_path


def test_scalars_are_event_accumulators(run_dir: Path) -> None:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    table, problem = read_run_scalars(run_dir, {"eval/mean_reward": "mean_reward", "eval/std_reward": "std_reward"})
    assert problem is None
    acc = EventAccumulator(str(run_dir / "tb_1"))
    acc.Reload()
    expected = {e.step: e.value for e in acc.Scalars("eval/mean_reward")}  # the accumulator keeps the later too
    got = table.dropna(subset=["mean_reward"]).set_index("step")["mean_reward"].to_dict()
    assert got == expected and got[40] == 7.25
    assert table.set_index("step").loc[50, "std_reward"] == 3.5
    assert "train/loss" not in table.columns and "loss" not in table.columns


def test_damage_is_found_not_half_read(run_dir: Path) -> None:
    (path,) = (run_dir / "tb_1").glob("events.out.tfevents.*")
    data = path.read_bytes()
    spans, problem = records(data, path.name)
    assert problem is None and spans[-1][1] + 4 == len(data)
    path.write_bytes(data[:-3])
    assert "truncated" in read_run_scalars(run_dir, {"eval/mean_reward": "r"})[1]
    flipped = bytearray(data)
    flipped[spans[2][0] + 1] ^= 0x01
    path.write_bytes(bytes(flipped))
    table, problem = read_run_scalars(run_dir, {"eval/mean_reward": "r"})
    assert "corrupt" in problem and table.empty


def _written(tmp_path: Path, steps: dict[int, list[str]]) -> Path:
    from torch.utils.tensorboard import SummaryWriter

    writer = SummaryWriter(log_dir=str(tmp_path / "tb_1"))
    for step, tags in steps.items():
        for tag in tags:
            writer.add_scalar(tag, float(step), step)
    writer.close()
    return tmp_path


TAGS = {"eval/mean_reward": "mean_reward", "eval/std_reward": "std_reward"}


def test_a_last_step_the_file_ends_within_is_left_out(tmp_path: Path) -> None:
    both = ["eval/mean_reward", "eval/std_reward"]
    table, problem = read_run_scalars(_written(tmp_path, {0: both, 10: both, 20: both[:1]}), TAGS)
    assert problem is None and table["step"].tolist() == [0, 10]
    assert table.notna().all().all()


def test_a_step_without_every_tag_before_the_last_is_named(tmp_path: Path) -> None:
    both = ["eval/mean_reward", "eval/std_reward"]
    table, problem = read_run_scalars(_written(tmp_path, {0: both, 10: both[:1], 20: both}), TAGS)
    assert table.empty and problem is not None
    assert "eval/std_reward" in problem and "step 10" in problem


def test_a_tag_never_written_is_no_column_and_the_steps_stay(tmp_path: Path) -> None:
    table, problem = read_run_scalars(_written(tmp_path, {0: ["eval/mean_reward"], 10: ["eval/mean_reward"]}), TAGS)
    assert problem is None and table["step"].tolist() == [0, 10] and "std_reward" not in table.columns
