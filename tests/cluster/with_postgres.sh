#!/usr/bin/env bash
# Runs COMMAND... against a throwaway PostgreSQL server: initdb and pg_ctl in
# a temporary folder, listening on a unix socket in that folder and on
# 127.0.0.1 at a free port, nowhere else. initdb refuses to run as root, so
# as root the server runs as Debian's unprivileged `postgres` user (runuser).
# Exports for the command:
#   VO_BENCH_TEST_POSTGRES_URL       postgresql://vobench@127.0.0.1:PORT/vobench (password from PGPASSFILE)
#   VO_BENCH_TEST_POSTGRES_ADMIN_URL the same for the `postgres` database, to create more databases
#   VO_BENCH_TEST_POSTGRES_PASSWORD  the vobench user's password (for the wrong-password checks)
#   PGPASSFILE                       a .pgpass with that password
# VO_BENCH_TEST_POSTGRES_FSYNC=on makes the server sync its WAL as a real one
# does (the benchmarks); tests run with fsync off.
# Stops the server by its pid (pg_ctl stop, then SIGKILL of that pid) and
# removes the folder, whatever the command's outcome; exits with its status.
# Exit 77 (a skip for CTest) when no PostgreSQL server binaries are installed.
set -uo pipefail
bindir=""
for d in /usr/lib/postgresql/*/bin; do [ -x "$d/initdb" ] && bindir="$d"; done
if [ -z "$bindir" ]; then
  echo "with_postgres: SKIPPED: no PostgreSQL server (initdb) under /usr/lib/postgresql; install Debian's postgresql"
  exit 77
fi
run_as=()
owner="$(id -un)"
if [ "$(id -u)" -eq 0 ]; then
  if ! id postgres > /dev/null 2>&1; then
    echo "with_postgres: SKIPPED: running as root and there is no 'postgres' user to run the server as (initdb refuses root)"
    exit 77
  fi
  run_as=(runuser -u postgres --)
  owner=postgres
fi
tmp="$(mktemp -d /tmp/vo-bench-pg.XXXXXX)"
chmod 755 "$tmp"
mkdir "$tmp/socket"
chown "$owner" "$tmp" "$tmp/socket"
password="pw-$RANDOM$RANDOM"
printf '%s\n' "$password" > "$tmp/pwfile"
chown "$owner" "$tmp/pwfile"
pid=""
stop() {
  if [ -f "$tmp/data/postmaster.pid" ]; then
    pid="$(head -1 "$tmp/data/postmaster.pid")"
    "${run_as[@]}" "$bindir/pg_ctl" -D "$tmp/data" -m fast -w -t 30 stop > /dev/null 2>&1
    if [ -n "$pid" ] && kill -0 "$pid" 2> /dev/null; then kill -KILL "$pid" 2> /dev/null; fi
  fi
  rm -rf "$tmp"
}
trap stop EXIT
if ! "${run_as[@]}" "$bindir/initdb" -D "$tmp/data" -U vobench --pwfile="$tmp/pwfile" -E UTF8 --locale=C \
     --auth-local=trust --auth-host=scram-sha-256 --no-sync > "$tmp/initdb.log" 2>&1; then
  echo "with_postgres: initdb failed:"; cat "$tmp/initdb.log"; exit 1
fi
# A port free when asked can be taken before the server binds it (by another
# test's client or server under ctest -j): a bind failure tries a new port.
started=""
for attempt in 1 2 3 4 5; do
  port="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
  if "${run_as[@]}" "$bindir/pg_ctl" -D "$tmp/data" -l "$tmp/server.log" -w -t 60 \
     -o "-c listen_addresses=127.0.0.1 -p $port -k $tmp/socket -c fsync=${VO_BENCH_TEST_POSTGRES_FSYNC:-off} -c max_connections=40" start > /dev/null 2> "$tmp/pg_ctl.log"; then
    started=yes
    break
  fi
  grep -q "could not bind\|already in use" "$tmp/server.log" || break
  echo "with_postgres: port $port was taken before the server bound it (attempt $attempt of 5)"
  rm -f "$tmp/server.log"
done
if [ -z "$started" ]; then
  echo "with_postgres: the server did not start:"; cat "$tmp/pg_ctl.log" "$tmp/server.log"; exit 1
fi
pid="$(head -1 "$tmp/data/postmaster.pid")"
"$bindir/psql" -h "$tmp/socket" -p "$port" -U vobench -d postgres -qc "CREATE DATABASE vobench" > /dev/null || exit 1
printf '127.0.0.1:%s:*:vobench:%s\n' "$port" "$password" > "$tmp/pgpass"
chmod 600 "$tmp/pgpass"
export PGPASSFILE="$tmp/pgpass"
export VO_BENCH_TEST_POSTGRES_URL="postgresql://vobench@127.0.0.1:$port/vobench"
export VO_BENCH_TEST_POSTGRES_ADMIN_URL="postgresql://vobench@127.0.0.1:$port/postgres"
export VO_BENCH_TEST_POSTGRES_PASSWORD="$password"
echo "with_postgres: server pid $pid on 127.0.0.1:$port and $tmp/socket"
"$@"
status=$?
exit $status
