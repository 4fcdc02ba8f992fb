"""The table that bench/mpi/mpi_pingpong.cpp prints, parsed in one place for scripts/evaluate and
bench/cost_report.sh (a copy of this in each once fell behind when the table gained columns)."""


def parse(text):
    """{bytes: dict(mpi_s, comm_s, mpi_least_s, least_bytes_per_s)}: per message size, plain MPI's
    and the communicator's median one-way seconds, plain MPI's least and the bandwidth from it."""
    rows = {}
    for line in text.splitlines():
        f = line.split()
        if len(f) == 9 and f[0].isdigit():
            rows[int(f[0])] = dict(mpi_s=float(f[1]), comm_s=float(f[3]), mpi_least_s=float(f[7]),
                                   least_bytes_per_s=float(f[8]))
    return rows
