"""A local worker process: `python -m elastic_fmu._worker`, driven over its stdin/stdout.

Messages are length-prefixed pickles. The first one names the extracted FMU and the plan; each
later one is a chunk of points, answered with their results once the whole chunk has run. The
FMU's library may print to stdout (fmpy does, and so may third-party code): before loading it the
worker moves its protocol stream to a private file descriptor and points fd 1 at stderr, so that
nothing but messages reaches the parent.
"""

import os
import pickle
import signal
import struct
import sys

_HEADER = struct.Struct("<Q")


def send(stream, obj):
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(_HEADER.pack(len(data)))
    stream.write(data)
    stream.flush()


def receive(stream):
    """The next message, or None at the end of the stream (the other side is gone)."""
    head = stream.read(_HEADER.size)
    if len(head) < _HEADER.size:
        return None
    (n,) = _HEADER.unpack(head)
    data = stream.read(n)
    if len(data) < n:
        return None
    return pickle.loads(data)


def main():
    # Ctrl-C reaches the whole process group; the parent decides what an interruption means.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    proto_in = os.fdopen(os.dup(0), "rb")
    proto_out = os.fdopen(os.dup(1), "wb")
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.dup2(2, 1)
    sys.stdout = sys.stderr

    from ._fmu import Simulator

    setup = receive(proto_in)
    if setup is None:
        return
    unzipdir, plan = setup
    try:
        sim = Simulator(unzipdir, plan).open()
    except Exception as e:
        send(proto_out, ("failed", str(e)))
        return
    send(proto_out, ("ready", os.getpid()))
    while True:
        msg = receive(proto_in)
        if msg is None or msg[0] == "exit":
            break
        _, values = msg
        try:
            send(proto_out, ("done", [sim.run(v) for v in values]))
        except BrokenPipeError:
            break
    sim.close()


if __name__ == "__main__":
    main()
