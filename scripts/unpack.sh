# shellcheck shell=bash
# Sourced by full_reproduction.sh (and its test, tests/unpack.rs).
# Copies the finished runs of a committed results folder `src` (compressed logs, as
# `--export` writes them) into the run folder `dst`, decompressed, with the planners'
# files: a run already in `dst` is kept. Each run is unpacked beside its place
# (`dst/.unpack-<run>`) and renamed into it whole, so an interrupted unpack never
# leaves a cut `episodes.csv` that looks finished. A folder that an older, cut unpack
# left (its `episodes.csv.gz` still beside `episodes.csv`) is unpacked again.
unpack() {
  local src=$1 dst=$2 d name tmp
  [ -d "$src" ] || return 0
  mkdir -p "$dst"
  rm -rf "$dst"/.unpack-*
  for d in "$src"/*/; do
    d=${d%/}
    name=$(basename "$d")
    [ -f "$d/done.json" ] && [ -f "$d/episodes.csv.gz" ] || continue
    if [ -f "$dst/$name/episodes.csv.gz" ] && [ -f "$dst/$name/done.json" ]; then
      rm -rf "${dst:?}/$name"
    fi
    [ ! -e "$dst/$name" ] || continue
    tmp="$dst/.unpack-$name"
    cp -r "$d" "$tmp"
    gunzip -c "$d/episodes.csv.gz" > "$tmp/episodes.csv"
    rm "$tmp/episodes.csv.gz"
    mv -T "$tmp" "$dst/$name"
  done
  if [ -d "$src/planners" ]; then
    mkdir -p "$dst/planners"
    cp -n "$src/planners"/* "$dst/planners/"
  fi
  return 0
}
