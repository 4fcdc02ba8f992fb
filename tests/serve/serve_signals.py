"""brickray serve stops cleanly and dies loudly: SIGTERM or SIGINT ends it with status 0 within 5 s
(alone, and under mpirun with every rank signalled, as scancel or Ctrl-C does), also with a client
connected mid-session; a rank killed under mpirun ends every process, non-zero, within 10 s.
Usage: serve_signals.py BRICKRAY DATA_DIR"""
import os
import shutil
import signal
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_lib import Engine, check, finish, open_ws  # noqa: E402

exe = sys.argv[1]
ARGS = ['builtin:marschner-lobb:48', '--size', '128x96']


def alive(pids):
    out = []
    for p in pids:
        try:
            with open('/proc/%d/stat' % p) as f:
                if f.read().split()[2] != 'Z':
                    out.append(p)
        except FileNotFoundError:
            pass
    return out


def rank_of(pid):
    with open('/proc/%d/environ' % pid, 'rb') as f:
        env = dict(v.split(b'=', 1) for v in f.read().split(b'\0') if b'=' in v)
    return int(env[b'OMPI_COMM_WORLD_RANK'])


for sig in (signal.SIGTERM, signal.SIGINT):
    e = Engine(exe, ARGS)
    ws = open_ws(e)
    ws.recv_json('hello')
    ws.send_json({'type': 'state', 'state': {'view': {'imageZoom': 1.5}}, 'interactive': True,
                  'seq': 1})
    rc, took = e.stop(sig)
    check('alone, %s with a client connected: exit 0 within 5 s' % sig.name,
          rc == 0 and took < 5, (rc, took, e.proc.stderr.read()[-300:]))
    e.kill()

if shutil.which('mpirun'):
    e = Engine(exe, ARGS + ['--threads', '1'], ranks=3)
    ws = open_ws(e)
    ws.recv_json('hello')
    ws.recv_frame()
    ranks = e.pids()
    rc, took = e.stop(signal.SIGTERM)
    check('mpirun -np 3, SIGTERM to every rank: every rank and mpirun exit 0 within 5 s',
          len(ranks) == 3 and rc == 0 and took < 5 and not alive(ranks), (ranks, rc, took))
    e.kill()

    for victim in (1, 0):
        e = Engine(exe, ARGS + ['--threads', '1'], ranks=3)
        ws = open_ws(e)
        ws.recv_json('hello')
        ws.recv_frame()
        ranks = sorted(e.pids(), key=rank_of)
        t0 = time.time()
        os.kill(ranks[victim], signal.SIGKILL)
        # Keep a client driving while the job dies: no rank may hang in a collective.
        try:
            ws.send_json({'type': 'state', 'state': {'view': {'imageZoom': 2}},
                          'interactive': True, 'seq': 2})
        except OSError:
            pass
        try:
            rc = e.proc.wait(10)
        except Exception:  # noqa: BLE001
            rc = None
        took = time.time() - t0
        time.sleep(0.2)
        left = alive(ranks)
        check('mpirun -np 3, rank %d killed: every process gone, non-zero, within 10 s (%.1f s)'
              % (victim, took), rc not in (None, 0) and took < 10 and not left, (rc, took, left))
        e.kill()
finish()
