#!/usr/bin/env bash
# Used to check the docs after moving files: scripts/check_doc_paths.sh prints each missing path.
# Every backticked or linked repo path (tests/, src/, scripts/, configs/, examples/, data/, docs/)
# in README.md, CHANGELOG.md and docs/**/*.md must exist (globs and placeholders skipped).
cd "$(git rev-parse --show-toplevel)"
missing=0; checked=0
for f in README.md CHANGELOG.md $(git ls-files 'docs/*.md' 'docs/**/*.md'); do
  dir=$(dirname "$f")
  # backticked paths
  grep -oE '`(tests|src|scripts|configs|examples|data|docs)/[^` ]*`' "$f" | tr -d '`' | while read -r p; do echo "$f ROOT $p"; done
  # markdown links (relative to the page)
  grep -oE '\]\([^)#: ]+' "$f" | sed 's/^](//' | while read -r p; do echo "$f $dir $p"; done
done | sort -u | while read -r f base p; do
  p=${p%%#*}; p=${p%.}; p=${p%,}; p=${p%:}
  case "$p" in https|http|mailto) continue;; esac
  case "$p" in *'<'*|*'*'*|*'...'*|*'…'*|*_N|*_N/*|*step_M*|*/sK/*|*'{'*) continue;; esac
  [ "$base" = ROOT ] && full="$p" || full="$base/$p"
  if [ ! -e "$full" ]; then echo "MISSING in $f: $p"; fi
done
