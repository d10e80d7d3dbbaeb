# Shared by the bench/*.sh scripts, which source it after `cd`-ing to the repository root: their option parsing
# and the checks they all make before running anything. Messages name the script ($0's file name).

# bench_parse_options "SPEC" "$@": reads the command line into the caller's shell variables. SPEC is a list of
# words: "--opt=var" takes a value (`--opt V` sets var=V), "--opt=var+" appends "--opt V" to the array var (kept
# as options to pass on), "--opt=var!" takes no value and sets var=1, and "--help=A,B" makes -h and --help print
# lines A to B of the script (its header comment, without the "# ") and exit 0. Anything else: exit 2.
bench_parse_options() {
  local bench_spec=$1 bench_word bench_var
  shift
  while [[ $# -gt 0 ]]; do
    bench_var=""
    for bench_word in $bench_spec; do
      if [[ ${bench_word%%=*} == "$1" || ($1 == -h && ${bench_word%%=*} == --help) ]]; then
        bench_var=${bench_word#*=}
      fi
    done
    case "$bench_var" in
      "") echo "${0##*/}: unknown option $1" >&2; exit 2 ;;
      *,*) sed -n "${bench_var}p" "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
      *!) printf -v "${bench_var%!}" 1; shift ;;
      *+) eval "${bench_var%+}+=(\"\$1\" \"\$2\")"; shift 2 ;;
      *) printf -v "$bench_var" '%s' "$2"; shift 2 ;;
    esac
  done
}

# The batchnav binary ($bin) and the dataset folder ($dataset) every script runs on.
bench_need_bin() {
  [[ -x $bin ]] || { echo "${0##*/}: $bin not found (run tools/setup.sh)" >&2; exit 2; }
}
bench_need_dataset() {
  [[ -d $dataset ]] || { echo "${0##*/}: dataset $dataset not found (tools/demo.sh makes data/proc-val)" >&2; exit 2; }
}
