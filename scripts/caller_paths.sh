# Sourced by the scripts before they cd to the repository root: paths given
# on their command line are relative to the caller's directory.
caller=$(pwd)
absolute() { if [[ "$1" == /* ]]; then echo "$1"; else echo "$caller/$1"; fi; }
