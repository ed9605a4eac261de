"""
Persistent durability state per asset, docs/durability.md section 6.

One JSON file per asset id (``vehicle/axle`` -> ``<state_dir>/vehicle/axle.durability.json``)
holds the accumulator's state, the asset id and a SHA-256 of the payload. A save writes a
temporary file in the same folder, fsyncs it and renames it over the old one (atomic on
POSIX), then fsyncs the folder: a process killed at any moment leaves either the previous
or the new complete file. The temporary is created exclusively (never through a link that
stands at its name) and is named after the writing process, so that the temporaries a
killed process left behind are removed at the next start. A file that does not parse
(a folder, a list, JSON nested too deep), fails its checksum, belongs to another asset or
does not fit the configuration is moved aside to ``*.corrupt-<n>`` and reported in
:class:`RestoreResult`; it is never silently replaced. Where it cannot be moved (a
read-only folder) the result says so and the sums start from zero all the same.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass
import hashlib
import json
import os
import tempfile
from typing import Optional

FORMAT = 'hypoid_ros.durability/1'
# Characters a state file name keeps as they are; every other one is written %XX (its UTF-8
# bytes), as are a leading '.' (no '.', '..' or hidden file) and '%' itself.
_KEPT = frozenset('ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-.')


class AssetIdError(ValueError):
    """The asset id cannot name a state file (it is empty)."""


class StateLockedError(RuntimeError):
    """Another running process holds the asset's state; ``str()`` is one line."""


def _safe_part(part):
    """Return one '/'-separated part of an asset id as a file name ('%' for an empty one)."""
    if not part:
        return '%'
    out = []
    for k, char in enumerate(part):
        if char in _KEPT and not (k == 0 and char == '.'):
            out.append(char)
        else:
            out.extend(f'%{byte:02X}' for byte in char.encode('utf-8'))
    return ''.join(out)


def state_path(state_dir, asset_id):
    """
    Return the state file of ``asset_id`` below ``state_dir``.

    The id is kept as given (in the file and on /diagnostics); its file name is derived:
    each '/'-separated part is a folder (the last one the file name), with letters, digits,
    '_', '-' and '.' kept and every other character written %XX, so that any id gives a
    file inside ``state_dir`` and two ids never share one: ``truck_0042/rear`` ->
    ``truck_0042/rear.durability.json``, ``axle 1`` -> ``axle%201.durability.json``,
    ``../x`` -> ``%2E./x.durability.json``.
    """
    asset_id = str(asset_id)
    if not asset_id:
        raise AssetIdError('asset_id: empty: expected the name of the asset whose damage '
                           'is accumulated')
    parts = [_safe_part(p) for p in asset_id.split('/')]
    return os.path.join(state_dir, *parts[:-1], parts[-1] + '.durability.json')


class StateLock:
    """
    An exclusive hold on a state file for as long as a process uses it.

    ``flock`` on ``<state file>.lock``: the operating system releases it when the holder
    ends, killed or not, so a lock file left behind never blocks a later start. The holder
    writes its pid into the file for the refusal's message.
    """

    def __init__(self, path):
        """Take the lock of state file ``path``; StateLockedError while another holds it."""
        import fcntl
        self.path = f'{path}.lock'
        os.makedirs(os.path.dirname(self.path) or '.', exist_ok=True)
        self._fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(self._fd, 32, 0).decode('ascii', 'replace').strip()
            os.close(self._fd)
            self._fd = None
            raise StateLockedError(
                f'{path}: the damage state is held by another running process'
                f'{f" (pid {holder})" if holder.isdigit() else ""}: one process per '
                'asset (set asset_id, or stop the other node)') from None
        os.ftruncate(self._fd, 0)
        os.pwrite(self._fd, f'{os.getpid()}\n'.encode('ascii'), 0)

    def release(self):
        """Give the lock up (closing the file releases it)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


_TMP = '.tmp-'


def _remove_quietly(path):
    try:
        os.unlink(path)
    except OSError:
        pass


def _process_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True         # another user's process
    return True


def remove_stale_temporaries(path):
    """
    Remove the save temporaries of ``path`` that processes no longer running left behind.

    A writer killed during a save leaves ``<path>.tmp-<pid>-<random>``; a temporary of a
    process that is still running (another writer's save in flight) is kept. Returns the
    removed paths.
    """
    folder = os.path.dirname(path) or '.'
    prefix = os.path.basename(path) + _TMP
    try:
        names = os.listdir(folder)
    except OSError:
        return []
    removed = []
    for name in names:
        pid_text = name[len(prefix):].split('-', 1)[0] if name.startswith(prefix) else ''
        if not pid_text.isdigit() or _process_alive(int(pid_text)):
            continue
        stale = os.path.join(folder, name)
        try:
            os.unlink(stale)
        except OSError:
            continue
        removed.append(stale)
    return removed


def _digest(payload_text):
    return hashlib.sha256(payload_text.encode('utf-8')).hexdigest()


def save_state(path, asset_id, payload):
    """Write ``payload`` (JSON-able) for ``asset_id`` to ``path`` atomically."""
    folder = os.path.dirname(path) or '.'
    os.makedirs(folder, exist_ok=True)
    text = json.dumps(payload, sort_keys=True, separators=(',', ':'))
    document = json.dumps({'format': FORMAT, 'asset_id': asset_id, 'sha256': _digest(text),
                           'payload': text})
    # mkstemp opens with O_CREAT | O_EXCL (and O_NOFOLLOW): nothing at the name is written
    # through. The pid in the name lets a later start remove what a killed writer left.
    fd, tmp = tempfile.mkstemp(prefix=f'{os.path.basename(path)}{_TMP}{os.getpid()}-',
                               dir=folder)
    try:
        with open(fd, 'w', encoding='utf-8') as stream:
            stream.write(document)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, path)
    except BaseException:
        # A full disk or a failed rename leaves no temporary behind.
        _remove_quietly(tmp)
        raise
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@dataclass(frozen=True)
class RestoreResult:
    """What :func:`restore_state` found: ``status`` 'restored', 'new' or 'corrupt'."""

    status: str
    payload: Optional[dict] = None
    message: str = ''
    moved_to: Optional[str] = None
    stale_removed: int = 0


class _Corrupt(Exception):
    pass


def _parse(text):
    try:
        return json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise _Corrupt(f'not a valid state file ({exc.__class__.__name__})') from None


def _read(path, asset_id):
    try:
        with open(path, 'rb') as stream:
            text = stream.read().decode('utf-8')
    except UnicodeDecodeError as exc:
        raise _Corrupt(f'not a valid state file ({exc.__class__.__name__})') from None
    except OSError as exc:
        raise _Corrupt(f'not readable as a state file ({exc.strerror or exc})') from None
    document = _parse(text)
    if not isinstance(document, dict) or document.get('format') != FORMAT:
        raise _Corrupt(f'not a {FORMAT} file')
    if document.get('asset_id') != asset_id:
        raise _Corrupt(f'belongs to asset {document.get("asset_id")!r}, not {asset_id!r}')
    text = document.get('payload')
    if not isinstance(text, str) or _digest(text) != document.get('sha256'):
        raise _Corrupt('checksum mismatch')
    payload = _parse(text)
    if not isinstance(payload, dict):
        raise _Corrupt(f'payload is a {type(payload).__name__}, expected an object')
    return payload


def _set_aside(path):
    n = 1
    while os.path.exists(f'{path}.corrupt-{n}'):
        n += 1
    target = f'{path}.corrupt-{n}'
    os.replace(path, target)
    return target


def restore_state(path, asset_id, check=None):
    """
    Read the state of ``asset_id`` from ``path``.

    :param check: optional callable taking the payload; a ValueError it raises (e.g. the
        accumulator's configuration check) marks the file as not usable, like corruption.
    :returns: :class:`RestoreResult`: 'new' when there is no file; 'restored' with the
        payload; 'corrupt' with the reason and where the file was moved.
    """
    stale = len(remove_stale_temporaries(path))
    if not os.path.lexists(path):
        return RestoreResult('new', message=f'{path}: no state yet', stale_removed=stale)
    try:
        payload = _read(path, asset_id)
        if check is not None:
            try:
                check(payload)
            except (KeyError, TypeError, ValueError, IndexError) as exc:
                raise _Corrupt(f'does not fit: {exc}') from None
    except _Corrupt as exc:
        try:
            moved = _set_aside(path)
        except OSError as move_error:
            return RestoreResult(
                'corrupt', stale_removed=stale,
                message=f'{path}: {exc}; could not be moved aside '
                        f'({move_error.strerror or move_error}): remove it by hand')
        return RestoreResult('corrupt', message=f'{path}: {exc}; moved to {moved}',
                             moved_to=moved, stale_removed=stale)
    return RestoreResult('restored', payload=payload, message=f'{path}: restored',
                         stale_removed=stale)


def adopt_state(old_path, old_asset, new_path, new_asset):
    """
    Carry ``old_asset``'s state over to ``new_asset`` when the new file does not exist yet.

    For a renamed default asset: the state is rewritten under the new id and the old file
    removed, so a restart does not begin from zero with the old sums orphaned. Nothing is
    done while a running process holds the old file, or when the old file is not a valid
    state of ``old_asset`` (its own restore sets it aside). Returns what was done ('' when
    nothing).
    """
    if os.path.lexists(new_path) or not os.path.isfile(old_path):
        return ''
    try:
        lock = StateLock(old_path)
    except (StateLockedError, OSError):
        return ''
    try:
        try:
            payload = _read(old_path, old_asset)
        except _Corrupt:
            return ''
        save_state(new_path, new_asset, payload)
        os.unlink(old_path)
    finally:
        lock.release()
    return (f'{old_path}: the state of the former default asset {old_asset!r} continues '
            f'as {new_asset!r} in {new_path}')


class PeriodicSaver:
    """
    Save a state every ``interval_s`` of the caller's clock, and on demand.

    :param path: the state file; :param asset_id: the asset; :param snapshot: callable
        returning the payload to save.
    """

    def __init__(self, path, asset_id, snapshot, interval_s):
        if not (interval_s >= 0.0):
            raise ValueError(f'interval_s: {interval_s!r}: expected a number >= 0 s')
        self.path, self.asset_id, self.snapshot = path, asset_id, snapshot
        self.interval_s = float(interval_s)
        self.last_save = None

    def due(self, now_s):
        """
        Return whether ``interval_s`` has passed since the last save at ``now_s``.

        A clock that went back past the last save (a replay started again) makes it due.
        """
        return self.last_save is None or not (
            0.0 <= now_s - self.last_save < self.interval_s)

    def maybe_save(self, now_s):
        """Save when ``interval_s`` has passed since the last save; return whether it did."""
        if not self.due(now_s):
            return False
        self.save(now_s)
        return True

    def save(self, now_s=None):
        """Save now (at shutdown, for instance)."""
        save_state(self.path, self.asset_id, self.snapshot())
        self.last_save = now_s
