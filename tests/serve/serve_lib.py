"""Shared client side of the brickray serve tests: start the engine, raw HTTP over a socket, and a
hand-made WebSocket client (RFC 6455 handshake and frames), Python's standard library only."""
import atexit
import base64
import hashlib
import json
import os
import re
import select
import signal
import socket
import struct
import subprocess
import sys
import time

MPIRUN = ['mpirun', '--oversubscribe', '--allow-run-as-root', '-np']
os.environ.setdefault('OMPI_MCA_rmaps_base_oversubscribe', '1')
os.environ.setdefault('OMPI_MCA_btl_vader_single_copy_mechanism', 'none')

FAILS = []


def check(name, ok, detail=''):
    print(('ok    ' if ok else 'FAIL  ') + name + ('' if ok else ': ' + str(detail)), flush=True)
    if not ok:
        FAILS.append(name)
    return ok


def finish():
    print('%s: %d failed' % (os.path.basename(sys.argv[0]), len(FAILS)))
    sys.exit(1 if FAILS else 0)


RUNNING = []


def _kill_all(*_):
    for e in list(RUNNING):
        e.kill()
    if _:
        sys.exit(1)


# An engine never outlives its test, even when CTest's timeout ends the test with SIGTERM.
atexit.register(_kill_all)
signal.signal(signal.SIGTERM, _kill_all)


class Engine:
    """brickray serve ARGS (under mpirun -np P when ranks > 1), its URL parsed from stdout."""

    def __init__(self, exe, args, ranks=1, timeout=120, env=None):
        cmd = [exe, 'serve'] + list(args) + ['--port', '0']
        if ranks > 1:
            cmd = MPIRUN + [str(ranks)] + cmd
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     env=env, start_new_session=True)
        RUNNING.append(self)
        self.cmd = cmd
        deadline = time.time() + timeout
        line = b''
        while time.time() < deadline:
            r, _, _ = select.select([self.proc.stdout], [], [], 0.5)
            if r:
                line = self.proc.stdout.readline()
                if b'serving on' in line or not line:
                    break
            if self.proc.poll() is not None:
                break
        m = re.search(rb'http://([^:/]+):(\d+)/\?token=([0-9a-f]{64})', line)
        if not m:
            err = self.proc.stderr.read().decode() if self.proc.poll() is not None else ''
            self.kill()
            raise RuntimeError('no URL line from %s: %r %s' % (cmd, line, err))
        self.line = line.decode()
        self.host, self.port, self.token = m.group(1).decode(), int(m.group(2)), m.group(3).decode()

    def pids(self):
        """The engine's processes: the binary itself, or mpirun's children."""
        if len(self.cmd) and self.cmd[0] != 'mpirun':
            return [self.proc.pid]
        out = subprocess.run(['pgrep', '-P', str(self.proc.pid)], capture_output=True, text=True)
        return [int(p) for p in out.stdout.split()]

    def get(self, path, **kw):
        return http_get(self.port, path, **kw)

    def url(self, path):
        sep = '&' if '?' in path else '?'
        return path + sep + 'token=' + self.token

    def stop(self, sig=signal.SIGTERM, timeout=10):
        """Sends sig to the engine (under mpirun: to every rank, as Slurm's scancel or a Ctrl-C
        to the process group does) and waits: (exit status, seconds taken)."""
        t0 = time.time()
        for pid in self.pids():
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        try:
            rc = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            rc = None
        return rc, time.time() - t0

    def kill(self):
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.proc.wait()


def rss_bytes(pid):
    with open('/proc/%d/status' % pid) as f:
        for line in f:
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) * 1024
    return 0


def fd_count(pid):
    return len(os.listdir('/proc/%d/fd' % pid))


def http_get(port, path, headers=None, raw=None, timeout=30, method='GET'):
    """(status, headers {lower-case name: value}, body) of one request on a fresh connection."""
    s = socket.create_connection(('127.0.0.1', port), timeout=timeout)
    try:
        if raw is None:
            h = {'Host': '127.0.0.1:%d' % port, 'Connection': 'close'}
            h.update(headers or {})
            raw = ('%s %s HTTP/1.1\r\n' % (method, path) +
                   ''.join('%s: %s\r\n' % kv for kv in h.items()) + '\r\n').encode()
        s.sendall(raw)
        data = b''
        while True:
            try:
                chunk = s.recv(65536)
            except (ConnectionResetError, socket.timeout):
                break
            if not chunk:
                break
            data += chunk
            head, sep, body = data.partition(b'\r\n\r\n')
            if sep:
                m = re.search(rb'(?i)content-length:\s*(\d+)', head)
                if m and len(body) >= int(m.group(1)):
                    break
    finally:
        s.close()
    head, _, body = data.partition(b'\r\n\r\n')
    lines = head.decode('latin-1').split('\r\n')
    if not lines or not lines[0].startswith('HTTP/'):
        return 0, {}, data
    status = int(lines[0].split()[1])
    hdrs = {}
    for l in lines[1:]:
        k, _, v = l.partition(':')
        hdrs[k.strip().lower()] = v.strip()
    return status, hdrs, body


class WebSocket:
    """A minimal RFC 6455 client: handshake, masked frames out, frames in (reassembled)."""

    def __init__(self, port, path, origin=None, timeout=30, extra=None):
        self.s = socket.create_connection(('127.0.0.1', port), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        h = ['GET %s HTTP/1.1' % path, 'Host: 127.0.0.1:%d' % port, 'Upgrade: websocket',
             'Connection: Upgrade', 'Sec-WebSocket-Key: ' + key, 'Sec-WebSocket-Version: 13']
        if origin:
            h.append('Origin: ' + origin)
        h += extra or []
        self.s.sendall(('\r\n'.join(h) + '\r\n\r\n').encode())
        data = b''
        while b'\r\n\r\n' not in data:
            chunk = self.s.recv(4096)
            if not chunk:
                break
            data += chunk
        head, _, self.buf = data.partition(b'\r\n\r\n')
        first = head.split(b'\r\n')[0].decode() if head else ''
        self.status = int(first.split()[1]) if first.startswith('HTTP/') else 0
        if self.status == 101:
            want = base64.b64encode(hashlib.sha1(
                (key + '258EAFA5-E914-47DA-95CA-C5AB0DC85B11').encode()).digest()).decode()
            if want.encode() not in head:
                raise RuntimeError('bad Sec-WebSocket-Accept')

    def send(self, payload, opcode=1):
        if isinstance(payload, str):
            payload = payload.encode()
        mask = os.urandom(4)
        n = len(payload)
        head = bytes([0x80 | opcode])
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 65536:
            head += bytes([0x80 | 126]) + struct.pack('>H', n)
        else:
            head += bytes([0x80 | 127]) + struct.pack('>Q', n)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.s.sendall(head + mask + masked)

    def send_json(self, obj):
        self.send(json.dumps(obj))

    def _read(self, n):
        while len(self.buf) < n:
            chunk = self.s.recv(1 << 20)
            if not chunk:
                raise ConnectionError('closed')
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def recv(self):
        """(opcode, payload) of the next whole message; pings answered, pongs skipped."""
        parts, op = [], None
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7f
            if n == 126:
                n = struct.unpack('>H', self._read(2))[0]
            elif n == 127:
                n = struct.unpack('>Q', self._read(8))[0]
            payload = self._read(n)
            code = b0 & 0x0f
            if code == 9:
                self.send(payload, 10)
                continue
            if code == 10:
                continue
            if code == 8:
                return 8, payload
            if code != 0:
                op = code
            parts.append(payload)
            if b0 & 0x80:
                return op, b''.join(parts)

    def recv_json(self, want=None, timeout=30):
        """The next text message (of type `want`, skipping others and frames)."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            op, p = self.recv()
            if op == 8:
                raise ConnectionError('closed by the engine: %r' % p)
            if op == 1:
                m = json.loads(p)
                if want is None or m.get('type') == want:
                    return m
        raise TimeoutError('no %s message' % want)

    def recv_frame(self, still=None, timeout=60):
        """(header, image bytes) of the next binary frame (still=True: the next lossless still,
        the PNG that follows a still's JPEG preview)."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            op, p = self.recv()
            if op == 8:
                raise ConnectionError('closed by the engine: %r' % p)
            if op == 2:
                n = struct.unpack('<I', p[:4])[0]
                h = json.loads(p[4:4 + n])
                if still is None or (h['still'] == still and (not still or h['lossless'])):
                    return h, p[4 + n:]
        raise TimeoutError('no frame')

    def close(self):
        try:
            self.send(struct.pack('>H', 1000), 8)
        except OSError:
            pass
        self.s.close()


def open_ws(engine, origin='auto'):
    if origin == 'auto':
        origin = 'http://127.0.0.1:%d' % engine.port
    return WebSocket(engine.port, '/ws?token=' + engine.token, origin=origin)
