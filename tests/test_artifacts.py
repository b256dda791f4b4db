"""Artifact I/O: round trips, byte-identical rewrites, atomicity, clear errors on bad files."""

from __future__ import annotations

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from meansend.artifacts import (
    PARAMS_KEY,
    VERSION_KEY,
    TableWriter,
    iter_batches,
    read_json,
    read_metadata,
    read_table,
    write_json,
    write_table,
)
from meansend.errors import ArtifactError

SCHEMA = pa.schema([
    ("scene_id", pa.int64()),
    ("position", pa.list_(pa.float64(), 3)),
    ("relation", pa.string()),
])


def _table(n: int = 4) -> pa.Table:
    return pa.table({
        "scene_id": list(range(n)),
        "position": [[0.1 * i, 0.2, 0.3] for i in range(n)],
        "relation": ["inside", "ontop", "behind", "beside"][:n] + ["beside"] * max(0, n - 4),
    }, schema=SCHEMA)


def test_round_trip_keeps_schema_and_metadata(tmp_path):
    path = tmp_path / "t.parquet"
    write_table(path, _table(), params={"seed": 0}, metadata={"camera": "{}"})
    back = read_table(path, SCHEMA)
    assert back.select(SCHEMA.names).to_pylist() == _table().to_pylist()
    meta = read_metadata(path)
    assert meta[VERSION_KEY] == "1"
    assert len(meta[PARAMS_KEY]) == 16
    assert meta["camera"] == "{}"


def test_rewrite_is_byte_identical_and_params_change_the_hash(tmp_path):
    a, b, c = tmp_path / "a.parquet", tmp_path / "b.parquet", tmp_path / "c.parquet"
    write_table(a, _table(), params={"seed": 0})
    write_table(b, _table(), params={"seed": 0})
    write_table(c, _table(), params={"seed": 1})
    assert a.read_bytes() == b.read_bytes()
    assert read_metadata(a)[PARAMS_KEY] != read_metadata(c)[PARAMS_KEY]


def test_streaming_writer_matches_rows(tmp_path):
    path = tmp_path / "s.parquet"
    with TableWriter(path, SCHEMA, params={}) as writer:
        writer.write(_table(2))
        writer.write(_table(3))
    expected = pa.concat_tables([_table(2), _table(3)]).to_pylist()
    assert read_table(path, SCHEMA).to_pylist() == expected
    assert [r for b in iter_batches(path, SCHEMA, batch_size=2) for r in b.to_pylist()] == expected


def test_streaming_writer_bytes_do_not_depend_on_batching(tmp_path):
    paths = []
    for i, batches in enumerate(([5], [1, 4], [2, 2, 1])):
        paths.append(tmp_path / f"b{i}.parquet")
        start = 0
        with TableWriter(paths[-1], SCHEMA, params={}, rows_per_group=2) as writer:
            for n in batches:
                writer.write(_table(5).slice(start, n))
                start += n
    assert paths[0].read_bytes() == paths[1].read_bytes() == paths[2].read_bytes()
    assert pq.ParquetFile(paths[0]).num_row_groups == 3


def test_failed_write_keeps_the_previous_file(tmp_path):
    path = tmp_path / "t.parquet"
    write_table(path, _table(), params={})
    before = path.read_bytes()
    with pytest.raises(RuntimeError), TableWriter(path, SCHEMA, params={}) as writer:
        writer.write(_table(1))
        raise RuntimeError("stage crashed")
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["t.parquet"]


def test_missing_file_is_one_line_naming_it(tmp_path):
    with pytest.raises(ArtifactError, match=r"missing.parquet: no such file"):
        read_table(tmp_path / "missing.parquet", SCHEMA)


def test_truncated_file_is_a_clear_error(tmp_path):
    path = tmp_path / "t.parquet"
    write_table(path, _table(), params={})
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(ArtifactError, match="t.parquet: not a readable Parquet file"):
        read_table(path, SCHEMA)


@pytest.mark.parametrize("streamed", [False, True])
def test_damaged_bytes_inside_a_page_are_found_by_its_checksum(tmp_path, streamed):
    # uncompressed, so that nothing but the page's CRC can tell: the damaged values would
    # decode as numbers like any others
    path = tmp_path / "d.parquet"
    table = _table(400)
    options = {"compression": "none", "use_dictionary": False}
    if streamed:
        with TableWriter(path, SCHEMA, params={}, rows_per_group=100, options=options) as writer:
            writer.write(table)
    else:
        write_table(path, table, params={}, options=options)
    data = bytearray(path.read_bytes())
    data[1000:1016] = bytes(16)  # inside the first column's data, far from the footer
    path.write_bytes(bytes(data))
    with pytest.raises(ArtifactError, match=r"d\.parquet: truncated or corrupt Parquet data "
                                            r"\(.*CRC checksum verification failed"):
        read_table(path, SCHEMA)
    with pytest.raises(ArtifactError, match="CRC checksum verification failed"):
        list(iter_batches(path, SCHEMA))


def test_garbage_file_is_a_clear_error(tmp_path):
    path = tmp_path / "g.parquet"
    path.write_text("not parquet at all")
    with pytest.raises(ArtifactError, match="g.parquet"):
        read_table(path, SCHEMA)


def test_wrong_schema_names_the_column(tmp_path):
    path = tmp_path / "t.parquet"
    write_table(path, _table(), params={})
    wrong_type = pa.schema([("scene_id", pa.string())])
    with pytest.raises(ArtifactError, match="column 'scene_id' is int64, expected string"):
        read_table(path, wrong_type)
    missing = pa.schema([("success", pa.bool_())])
    with pytest.raises(ArtifactError, match="missing column 'success'"):
        read_table(path, missing)


def test_json_round_trip_writes_nan_as_null(tmp_path):
    path = tmp_path / "m.json"
    write_json(path, {"b": float("nan"), "a": [1, 2.5]})
    assert path.read_text().startswith('{\n  "a"')
    assert read_json(path) == {"a": [1, 2.5], "b": None}
    path.write_text("{broken")
    with pytest.raises(ArtifactError, match="m.json: not valid JSON"):
        read_json(path)
