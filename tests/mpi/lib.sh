# Shared start of the MPI test scripts (sourced, not a test: ctest runs mpi_*.sh only): the
# binary as an absolute path in $BR, a fresh folder $T made current and removed at exit, and
# mpirun as "${MPIRUN[@]}" P, oversubscribed so that any rank count runs on 2 cores.
BR=$(readlink -f "$1")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T" || exit 1
MPIRUN=(mpirun --oversubscribe --allow-run-as-root -np)
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
