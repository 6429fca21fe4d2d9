# Shell helpers for the e2e scripts that damage output files on purpose (sourced; they call
# the h5py interpreter the sourcing script keeps in $py).

# shorten IN OUT COLUMN: a copy of IN whose COLUMN (a path in the file) is one row short.
shorten() {
  cp "$1" "$2"
  $py -c '
import sys, h5py
f = h5py.File(sys.argv[1], "a")
c = sys.argv[2]
v = f[c][:-1]
del f[c]
f[c] = v' "$2" "$3"
}
