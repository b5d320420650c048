# Sourced by the scripts that train shipped models (scripts/train-*.sh), after they set $repo
# and $talon: `run CMD...` prints and runs a command and keeps both in $log; `transcript`
# prints that log as MODELS.md shows it (the binary as build/bin/talon, paths relative to the
# repository, Online Evolution's per-round progress lines left out).
log=$(mktemp)
run() { echo "\$ $*" | tee -a "$log"; "$@" 2>/dev/null | tee -a "$log"; }
transcript() {
  echo "Commands and their output:"
  echo
  echo '```'
  tr '\r' '\n' < "$log" | grep -v '^round ' | sed -e 's#^\$ '"$talon"' #$ build/bin/talon #' -e 's#'"$repo"'/##g'
  echo '```'
}
