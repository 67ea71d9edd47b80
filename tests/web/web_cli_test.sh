#!/usr/bin/env bash
# CLI test of `artimate web` (CTest web_cli): bad bundles give one clear error and no site,
# a bundle without audio gives a site (kept for web_browser_default as cli/site-no-audio),
# usage errors exit 2, --serve serves the site on localhost.
#   web_cli_test.sh ARTIMATE BUNDLE WORK tests/cli/lib.sh
set -u
exe="$1" bundle="$2" work="$3"
# shellcheck source=../cli/lib.sh
source "$4"
[ -f "$bundle/manifest.json" ] || fail "no bundle at $bundle"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1

# A bundle without model.glb.
cp -r "$bundle" no-glb && rm no-glb/model.glb
expect_error_exit 1 "no-glb/model.glb" "$exe" web no-glb -o site-no-glb
nothing_written site-no-glb
echo "ok   no model.glb: $(cat err.txt)"

# A segmentation that runs past the audio's end.
cp -r "$bundle" long-lab && printf '99.000000 26 extra\n' >> long-lab/segmentation.lab
expect_error_exit 1 "segmentation.lab: tier '.*' ends at 99.000 s, after the end of the audio" \
  "$exe" web long-lab -o site-long-lab --no-measures
nothing_written site-long-lab
echo "ok   segmentation past the audio: $(cat err.txt)"

# Unknown measure (library InputError) and usage errors.
expect_error_exit 1 "curvy" "$exe" web "$bundle" -o site-bad-measure --measures curvy
nothing_written site-bad-measure
expect_error_exit 2 "--port is for --serve" "$exe" web "$bundle" -o site-port --port 9000
nothing_written site-port
echo "ok   unknown measure and --port without --serve refused"

# A bundle without audio: a site whose page says the timeline shows labels only.
cp -r "$bundle" no-audio && rm no-audio/audio.wav
python3 - no-audio/manifest.json <<'PY' || fail "cannot edit the manifest"
import json, sys
m = json.load(open(sys.argv[1]))
if isinstance(m.get("files"), list):
    m["files"] = [f for f in m["files"] if f != "audio.wav"]
json.dump(m, open(sys.argv[1], "w"), indent=2)
PY
"$exe" web no-audio -o site-no-audio --no-measures > out.txt 2> err.txt || fail "no-audio site: $(cat err.txt)"
grep -q "no audio.wav: the page's timeline shows the labels only" err.txt || fail "no warning about the audio: $(cat err.txt)"
for f in index.html viewer.js data.js model.glb segmentation.lab; do
  [ -s "site-no-audio/$f" ] || fail "site-no-audio/$f missing"
done
[ ! -e site-no-audio/audio.wav ] || fail "site-no-audio/audio.wav written"
cmp -s no-audio/model.glb site-no-audio/model.glb || fail "model.glb is not the bundle's"
grep -q '"audio":null' site-no-audio/data.js || fail "data.js has audio"
echo "ok   no audio: $(head -1 err.txt)"

# An existing site is kept unless --force.
expect_error_exit 1 "site-no-audio: already exists \(use --force" "$exe" web no-audio -o site-no-audio --no-measures
"$exe" --quiet web no-audio -o site-no-audio --no-measures --force || fail "--force did not replace"
echo "ok   existing site kept without --force, replaced with it"

# --serve on a free port: index.html and data.js come back; paths outside the site do not.
"$exe" web no-audio -o site-serve --no-measures --serve --port 0 > serve.txt 2> serve-err.txt &
pid=$!
port=""
for _ in $(seq 1 100); do
  port=$(sed -n 's|^serving at http://127.0.0.1:\([0-9]*\)/.*|\1|p' serve.txt)
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || { kill "$pid"; fail "--serve printed no address: $(cat serve.txt serve-err.txt)"; }
python3 - "$port" <<'PY'
import sys, urllib.request, urllib.error
base = "http://127.0.0.1:%s" % sys.argv[1]
r = urllib.request.urlopen(base + "/")
body = r.read().decode()
assert r.status == 200 and "text/html" in r.headers["Content-Type"] and "viewer.js" in body, r.headers
r = urllib.request.urlopen(base + "/data.js")
assert r.status == 200 and r.read().startswith(b"// Written by `artimate web`")
r = urllib.request.urlopen(base + "/model.glb")
assert r.headers["Content-Type"] == "model/gltf-binary" and r.read()[:4] == b"glTF"
for bad, code in (("/nothing.js", 404), ("/%2e%2e/no-audio/manifest.json", 403)):
    try:
        urllib.request.urlopen(base + bad)
        raise SystemExit("%s was served" % bad)
    except urllib.error.HTTPError as e:
        assert e.code == code, (bad, e.code)
print("ok   --serve on port %s: index.html, data.js, model.glb; 404 and 403 otherwise" % sys.argv[1])
PY
rc=$?
kill "$pid"; wait "$pid" 2>/dev/null
[ "$rc" -eq 0 ] || fail "--serve checks"
echo "web_cli: all checks passed"
