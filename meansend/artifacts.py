"""Parquet and JSON artifacts: explicit Arrow schemas, params hashes, atomic writes, checked reads.

Every table meansend writes carries, in its schema metadata, the schema version and a hash
of the params that made it. Writes go to a temporary file beside the target, then a rename,
so a failed stage never leaves a half-written artifact or destroys the previous one.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from meansend.errors import ArtifactError

SCHEMA_VERSION = "1"
VERSION_KEY = "meansend.schema_version"
PARAMS_KEY = "meansend.params_hash"
ACTION_KEY = "meansend.action"  # the action a per-action table was made for


def params_hash(params: Mapping[str, Any]) -> str:
    """A short, stable digest of plain params data (sorted-key JSON)."""
    text = json.dumps(params, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


class _Swap:
    """A finished temporary file or folder and the target it replaces (`commit`), or is
    removed instead of (`discard`). In a group, `commit` keeps what it replaced aside until
    `settle`, so that `undo` can put it back."""

    def __init__(self, tmp: Path, path: Path, folder: bool) -> None:
        self.tmp, self.path, self.folder = tmp, path, folder
        self.aside: Path | None = None  # the replaced file, or a folder holding the replaced one

    def check(self) -> None:
        """What would make the rename fail, found before any rename of a group is done."""
        if not self.folder and self.path.is_dir():
            raise IsADirectoryError(21, "Is a directory")

    def commit(self, *, undoable: bool = False) -> None:
        """Put the temporary in place of the target; on a failure, the target as it was."""
        if not self.folder and not undoable:
            os.replace(self.tmp, self.path)  # one rename: the target is never missing
            return
        try:
            if self.path.exists():
                if self.folder:
                    self.aside = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.",
                                                       suffix=".old", dir=self.path.parent))
                    os.replace(self.path, self.aside / self.path.name)
                else:
                    fd, aside = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".old",
                                                 dir=self.path.parent)
                    os.close(fd)
                    self.aside = Path(aside)
                    os.replace(self.path, self.aside)
            os.replace(self.tmp, self.path)
        except BaseException:
            self._restore()
            raise
        if not undoable:
            self.settle()

    def undo(self) -> None:
        """After `commit`: the new file or folder back to its temporary path, the old in place."""
        if self.path.exists() and not self.tmp.exists():
            os.replace(self.path, self.tmp)
        self._restore()

    def _restore(self) -> None:
        if self.aside is None:
            return
        old = self.aside / self.path.name if self.folder else self.aside
        if old.exists() and not self.path.exists():
            os.replace(old, self.path)
        self.settle()

    def settle(self) -> None:
        """Remove what `commit` set aside (nothing, once it is back in place)."""
        if self.aside is not None:
            if self.folder:
                shutil.rmtree(self.aside, ignore_errors=True)
            else:
                self.aside.unlink(missing_ok=True)
            self.aside = None

    def discard(self) -> None:
        if self.folder:
            shutil.rmtree(self.tmp, ignore_errors=True)
        else:
            self.tmp.unlink(missing_ok=True)


# The swaps of the `written_together` block in progress (None: none is), in the order their
# writes finished; process-wide, so that a stage's threads write into the same group.
_pending: list[_Swap] | None = None


@contextmanager
def written_together() -> Iterator[None]:
    """Every `atomic_path` and `atomic_dir` write that finishes inside the block replaces its
    target only when the block ends without an error, all together, in the order they
    finished; on an error or an interrupt none does and their temporary files are removed.

    `run_stage` runs every stage inside one, so that a stage that fails after writing some
    of its outputs keeps all of the previous run's, not a mix of two runs. A rename the
    filesystem refuses when the block ends (a folder where a file goes is found when its
    write finishes), or an interrupt while they are done, puts back every target already
    replaced, and a refused one is an ArtifactError naming its target. Nested blocks join the
    outermost: their writes wait for its end, and its failure undoes them too.
    """
    global _pending
    if _pending is not None:
        yield
        return
    pending: list[_Swap] = []
    _pending = pending
    try:
        yield
    except BaseException:
        _pending = None
        for swap in reversed(pending):
            swap.discard()
        raise
    _pending = None
    done: list[_Swap] = []
    try:
        for swap in pending:
            swap.commit(undoable=True)
            done.append(swap)
    except BaseException as exc:
        for swap in reversed(done):
            try:
                swap.undo()
            except OSError:
                pass  # the rest are still put back
        for swap in reversed(pending):
            swap.discard()
        if isinstance(exc, OSError):
            raise _write_error(_named(pending[len(done)].path, pending), exc) from None
        raise
    for swap in done:
        swap.settle()


def _named(path: Path, pending: list[_Swap]) -> Path:
    """`path` as its user knows it: inside a pending folder's temporary, under its target."""
    for swap in pending:
        if swap.folder and swap.tmp in path.parents:
            return swap.path / path.relative_to(swap.tmp)
    return path


def _finish(swap: _Swap) -> None:
    """Rename `swap` into place now, or at the end of the `written_together` block."""
    if _pending is None:
        swap.commit()
    else:
        swap.check()
        _pending.append(swap)


def _forget(folder: Path) -> None:
    """Drop the pending writes inside `folder`, a temporary folder being removed: a caller
    that catches the folder's failure must not see them renamed at the end of the block."""
    if _pending is not None:
        _pending[:] = [s for s in _pending if folder not in s.tmp.parents]


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside `path`; on success it replaces `path` (at the end of a
    `written_together` block, if in one), on error it is removed.

    A write the filesystem refuses (no space, no permission, a read-only mount) is an
    ArtifactError naming `path`, and the previous file is left as it was.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
    except OSError as exc:
        raise _write_error(path, exc) from None
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp's 0600 would make artifacts private to one user
        yield Path(tmp)
        _finish(_Swap(Path(tmp), path, folder=False))
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise _write_error(path, exc) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@contextmanager
def atomic_dir(path: str | Path) -> Iterator[Path]:
    """Yield a temporary folder beside `path`; on success it replaces the folder `path` whole
    (no file of an earlier run is left in it; at the end of a `written_together` block, if in
    one), on error it is removed and `path` is kept."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent))
    except OSError as exc:
        raise _write_error(path, exc) from None
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        yield tmp
        _finish(_Swap(tmp, path, folder=True))
    except OSError as exc:
        _forget(tmp)
        shutil.rmtree(tmp, ignore_errors=True)
        raise _write_error(path, exc) from None
    except BaseException:
        _forget(tmp)
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def _write_error(path: Path, exc: OSError) -> ArtifactError:
    """The one line of a write the filesystem refused: the target and the system's reason."""
    reason = exc.strerror or (str(exc).splitlines() or [type(exc).__name__])[0]
    return ArtifactError(f"{path}: cannot write ({reason})")


def schema_version(schema: pa.Schema) -> str:
    """The version a schema declares in its own metadata (`VERSION_KEY`), else SCHEMA_VERSION."""
    return (schema.metadata or {}).get(VERSION_KEY.encode(), SCHEMA_VERSION.encode()).decode()


def _with_metadata(schema: pa.Schema, params: Mapping[str, Any],
                   metadata: Mapping[str, str] | None) -> pa.Schema:
    meta = {VERSION_KEY: schema_version(schema), PARAMS_KEY: params_hash(params),
            **(metadata or {})}
    return schema.with_metadata({k: str(v) for k, v in sorted(meta.items())})


# Every page carries a CRC of its bytes, checked on every read: without it, damaged bytes
# inside a page can decode into wrong values with no error (zstd catches some, not all).
WRITE_OPTIONS = {"compression": "zstd", "write_statistics": False, "write_page_checksum": True}


def write_table(path: str | Path, table: pa.Table, *, params: Mapping[str, Any],
                metadata: Mapping[str, str] | None = None,
                options: Mapping[str, Any] | None = None) -> None:
    """Write `table` (already in its explicit schema) atomically as zstd Parquet; `options`:
    more keyword arguments of pyarrow's Parquet writer (encodings, compression level)."""
    table = table.replace_schema_metadata(None)
    table = table.cast(_with_metadata(table.schema, params, metadata))
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, **{**WRITE_OPTIONS, **(options or {})})


class TableWriter:
    """Write a large table in row groups of `rows_per_group` rows, atomically.

    Rows are buffered across `write` calls, so the file's bytes depend only on the rows and
    `rows_per_group`, not on how the caller batched them (chunks of a worker pool). Use as a
    context manager; the last, shorter row group is written when the block ends. `options`:
    more keyword arguments of pyarrow's ParquetWriter (encodings, compression level).
    """

    def __init__(self, path: str | Path, schema: pa.Schema, *, params: Mapping[str, Any],
                 metadata: Mapping[str, str] | None = None, rows_per_group: int = 32,
                 options: Mapping[str, Any] | None = None) -> None:
        if rows_per_group < 1:
            raise ValueError(f"rows_per_group must be >= 1, got {rows_per_group}")
        self._path = Path(path)
        self._schema = _with_metadata(schema, params, metadata)
        self._rows_per_group = rows_per_group
        self._options = dict(options or {})
        self._pending: list[pa.Table] = []
        self._pending_rows = 0
        self._context = atomic_path(self._path)
        self._writer: pq.ParquetWriter | None = None

    def __enter__(self) -> TableWriter:
        tmp = self._context.__enter__()
        self._writer = pq.ParquetWriter(tmp, self._schema, **{**WRITE_OPTIONS, **self._options})
        return self

    def write(self, table: pa.Table) -> None:
        """Append the rows of `table` (same fields as the schema)."""
        assert self._writer is not None, "TableWriter used outside its with-block"
        self._pending.append(table.replace_schema_metadata(None).cast(self._schema))
        self._pending_rows += table.num_rows
        if self._pending_rows >= self._rows_per_group:
            self._flush(whole_groups_only=True)

    def _flush(self, *, whole_groups_only: bool) -> None:
        """Write the buffer as row groups of `rows_per_group` rows, joining it once; with
        `whole_groups_only`, rows short of a whole group stay buffered."""
        buffered = pa.concat_tables(self._pending).combine_chunks()
        n = self._rows_per_group
        end = buffered.num_rows - buffered.num_rows % n if whole_groups_only else buffered.num_rows
        for start in range(0, end, n):
            self._writer.write_table(buffered.slice(start, min(n, end - start)), row_group_size=n)
        rest = buffered.slice(end)
        self._pending = [rest] if rest.num_rows else []
        self._pending_rows = rest.num_rows

    def __exit__(self, *exc: Any) -> None:
        assert self._writer is not None
        if exc[0] is None and self._pending_rows:
            self._flush(whole_groups_only=False)
        self._writer.close()
        self._context.__exit__(*exc)


def _open(path: str | Path) -> pq.ParquetFile:
    path = Path(path)
    if not path.is_file():
        raise ArtifactError(f"{path}: no such file (has the stage that makes it run?)")
    try:
        # No pre-buffering: it reads whole row groups (tens of frames) ahead into fresh
        # buffers, whose page faults cost segment more than the reads they save.
        return pq.ParquetFile(path, pre_buffer=False, page_checksum_verification=True)
    except (pa.ArrowException, OSError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ArtifactError(f"{path}: not a readable Parquet file ({reason})") from None


def read_metadata(path: str | Path) -> dict[str, str]:
    """The schema metadata of a Parquet artifact, as strings."""
    meta = _open(path).schema_arrow.metadata or {}
    return {k.decode(): v.decode() for k, v in meta.items()}


def check_schema(path: str | Path, actual: pa.Schema, expected: pa.Schema) -> None:
    """Every field of `expected` must be in `actual` with its type; else ArtifactError."""
    for field in expected:
        index = actual.get_field_index(field.name)
        if index < 0:
            raise ArtifactError(f"{path}: missing column {field.name!r} (wrong schema)")
        if not actual.field(index).type.equals(field.type):
            raise ArtifactError(f"{path}: column {field.name!r} is {actual.field(index).type}, "
                                f"expected {field.type}")


def check_stamp(path: str | Path, metadata: Mapping[str, str],
                params: Mapping[str, Any] | None = None, version: str = SCHEMA_VERSION,
                action: str | None = None) -> None:
    """The schema `version` this code writes for the file, and, where the reader knows them,
    the action it was made for and the hash of the params that made it (`params`: the sections
    of its stage and of every stage upstream, `meansend.config.STAMPED`); a foreign or stale
    artifact is an ArtifactError naming the file."""
    found = metadata.get(VERSION_KEY)
    if found is None:
        raise ArtifactError(f"{path}: not a meansend artifact (no {VERSION_KEY} in its metadata)")
    if found != version:
        raise ArtifactError(f"{path}: schema version {found}, this code reads {version} "
                            "(a stale artifact: run the stage that makes it again)")
    if action is not None:  # before the params, whose stamp names the action's own section
        check_action(path, metadata, action)
    if params is not None:
        expected, found = params_hash(params), metadata.get(PARAMS_KEY)
        if found != expected:
            raise ArtifactError(f"{path}: made with other params than params.yaml's (hash {found}, "
                                f"expected {expected}): run the stage that makes it again")


def check_action(path: str | Path, metadata: Mapping[str, str], action: str) -> None:
    """A per-action artifact must have been made for `action`; else an ArtifactError."""
    if metadata.get(ACTION_KEY) != action:
        raise ArtifactError(f"{path}: made for action {metadata.get(ACTION_KEY)!r}, not {action!r} "
                            "(another action's artifact)")


def _checked(path: str | Path, schema: pa.Schema, params: Mapping[str, Any] | None,
             action: str | None) -> pq.ParquetFile:
    file = _open(path)
    meta = file.schema_arrow.metadata or {}
    check_stamp(path, {k.decode(): v.decode() for k, v in meta.items()}, params,
                schema_version(schema), action)
    check_schema(path, file.schema_arrow, schema)
    return file


def read_table(path: str | Path, schema: pa.Schema, columns: list[str] | None = None, *,
               params: Mapping[str, Any] | None = None, action: str | None = None) -> pa.Table:
    """Read a Parquet artifact, checked against `schema` and its stamp (`check_stamp`: the
    version `schema` declares, the hash of `params` and the `action` if given); only
    `columns` if given."""
    file = _checked(path, schema, params, action)
    try:
        return file.read(columns=columns)
    except (pa.ArrowException, OSError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ArtifactError(f"{path}: truncated or corrupt Parquet data ({reason})") from None


def iter_batches(path: str | Path, schema: pa.Schema, *, batch_size: int = 64,
                 columns: list[str] | None = None,
                 params: Mapping[str, Any] | None = None,
                 action: str | None = None) -> Iterator[pa.RecordBatch]:
    """Stream a large artifact (rendered frames) in record batches, checked as `read_table` does."""
    file = _checked(path, schema, params, action)
    try:
        yield from file.iter_batches(batch_size=batch_size, columns=columns)
    except (pa.ArrowException, OSError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ArtifactError(f"{path}: truncated or corrupt Parquet data ({reason})") from None


def check_probabilities(path: str | Path, probability: Any, scene_id: Any) -> None:
    """Each probability finite and in [0, 1]; else an ArtifactError naming the file and the
    first scene whose probability is not (a NaN would count as a failure below any threshold)."""
    probability = np.asarray(probability, dtype=np.float64)
    bad = np.flatnonzero(~((probability >= 0) & (probability <= 1)))
    if len(bad):
        raise ArtifactError(f"{path}: scene {int(np.asarray(scene_id)[bad[0]])} has probability "
                            f"{float(probability[bad[0]])}, not in [0, 1]")


def check_finite(path: str | Path, table: pa.Table) -> None:
    """Every float of `table` finite, its list columns' values included; else an
    ArtifactError naming the file, the first such scene (`scene_id`) and its column."""
    for name in table.column_names:
        column = table.column(name).combine_chunks()
        kind = column.type
        if pa.types.is_list(kind) or pa.types.is_fixed_size_list(kind):
            if not pa.types.is_floating(kind.value_type):
                continue
            values = pc.list_flatten(column)
            rows = pc.list_parent_indices(column).to_numpy()
        elif pa.types.is_floating(kind):
            values, rows = column, np.arange(len(column))
        else:
            continue
        bad = rows[~pc.is_finite(values).to_numpy(zero_copy_only=False)]
        if len(bad):
            scene = table.column("scene_id")[int(bad[0])].as_py()
            raise ArtifactError(f"{path}: scene {scene} has a non-finite {name} value")


def unique_ids(path: str | Path, ids: Any, what: str = "scene id") -> None:
    """Each id once; else an ArtifactError naming the file and the first repeated id."""
    seen: set[int] = set()
    for value in ids:
        value = int(value)
        if value in seen:
            raise ArtifactError(f"{path}: duplicate {what} {value}")
        seen.add(value)


def write_text(path: str | Path, text: str) -> None:
    """Write a text artifact (CSV, JSON) atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_json(path: str | Path, obj: Any) -> None:
    """Write JSON atomically: sorted keys, indent 2, NaN written as null."""
    write_text(path, json.dumps(_nan_to_none(obj), indent=2, sort_keys=True, allow_nan=False) + "\n")


def read_json(path: str | Path) -> Any:
    """Read a JSON artifact; a missing or invalid file is an ArtifactError naming it."""
    path = Path(path)
    if not path.is_file():
        raise ArtifactError(f"{path}: no such file (has the stage that makes it run?)")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ArtifactError(f"{path}: not valid JSON (line {exc.lineno})") from None
    except UnicodeDecodeError as exc:
        raise ArtifactError(f"{path}: not valid UTF-8 (byte {exc.start})") from None


def _nan_to_none(obj: Any) -> Any:
    if isinstance(obj, float) and obj != obj:
        return None
    if isinstance(obj, Mapping):
        return {str(k): _nan_to_none(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_nan_to_none(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalars
        return _nan_to_none(obj.item())
    return obj
