#!/usr/bin/env bash
# Makes the DDS Security PKI of a lungstream deployment with the openssl CLI:
# an identity CA and a permissions CA (ECDSA P-256), one identity per
# participant, the signed governance document and each participant's signed
# permissions, laid out as one complete --security folder per participant.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage:
  make-pki.sh DIR [--headsets N] [--days D]
  make-pki.sh DIR --add NAME --role ROLE [--publish T,...] [--subscribe T,...]
                  [--not-before TIME] [--not-after TIME] [--permissions-not-after TIME]

Makes DIR/ca/ (the two CAs, their keys and the unsigned documents: keep it off
the headsets) and one folder per participant, each holding everything
`--security FOLDER` needs:
  DIR/server/  DIR/headset-1/ .. DIR/headset-N/  DIR/gateway/  DIR/operator/
    identity_ca.pem  identity.pem  identity_key.pem
    permissions_ca.pem  governance.p7s  permissions.p7s

Options:
  --headsets N   headset folders to make (default 1)
  --days D       validity of the CAs, identities and permissions (default 365)
  --add NAME     add one participant to an existing DIR, signed by its CAs
                 (a new headset, or a replacement identity when rotating)
  --role ROLE    what NAME may do: server, headset, gateway or operator
  --publish, --subscribe T,...   topics (without lungstream/v1/) replacing
                 the role's own lists; "none" for an empty list
  --not-before, --not-after TIME   the identity's and permissions' validity,
                 UTC, as `date -d` reads it (2027-01-01T00:00:00, "2 days ago");
                 default: now to now + --days
  --permissions-not-after TIME     the permissions' end alone

Roles (topics lungstream/v1/...):
  server    publishes stream, keyframe, frame, time_reply; subscribes
            control, status, breath, breathing_control, time_request
  headset   subscribes stream, keyframe, frame, time_reply; publishes
            control, status, time_request (the clock exchange)
  gateway   publishes breath
  operator  publishes breathing_control; subscribes stream, keyframe, frame

DIR must not exist or be empty (nothing is overwritten), except with --add,
which needs DIR/ca/ and refuses a NAME that exists.
EOF
}

die() {
  echo "make-pki: $*" >&2
  exit 2
}

dir=""
headsets=1
days=365
add=""
role=""
publish=""
subscribe=""
not_before=""
not_after=""
permissions_not_after=""
while (($#)); do
  case "$1" in
    -h | --help) usage; exit 0 ;;
    --headsets) headsets="${2:?--headsets needs a number}"; shift 2 ;;
    --days) days="${2:?--days needs a number}"; shift 2 ;;
    --add) add="${2:?--add needs a name}"; shift 2 ;;
    --role) role="${2:?--role needs a role}"; shift 2 ;;
    --publish) publish="${2:?--publish needs topics}"; shift 2 ;;
    --subscribe) subscribe="${2:?--subscribe needs topics}"; shift 2 ;;
    --not-before) not_before="${2:?--not-before needs a time}"; shift 2 ;;
    --not-after) not_after="${2:?--not-after needs a time}"; shift 2 ;;
    --permissions-not-after) permissions_not_after="${2:?needs a time}"; shift 2 ;;
    -*) die "unknown option $1 (see --help)" ;;
    *) [[ -z "$dir" ]] || die "one DIR only (got '$dir' and '$1')"; dir="$1"; shift ;;
  esac
done
[[ -n "$dir" ]] || { usage >&2; exit 2; }
[[ "$headsets" =~ ^[0-9]+$ ]] || die "--headsets: '$headsets' is not a number"
[[ "$days" =~ ^[1-9][0-9]*$ ]] || die "--days: '$days' is not a positive number"
command -v openssl >/dev/null || die "openssl not found (apt-get install openssl)"

# ISO time (UTC) -> seconds since the epoch; dies naming the option.
epoch_of() {
  TZ=UTC date -u -d "$2" +%s 2>/dev/null || die "$1: '$2' is not a time (YYYY-MM-DDTHH:MM:SS UTC, or what date -d reads)"
}
iso() { date -u -d "@$1" +%Y-%m-%dT%H:%M:%S; }
asn1() { date -u -d "@$1" +%Y%m%d%H%M%SZ; }

now=$(date -u +%s)
# Certificates start a minute back so a peer's slightly slow clock accepts them.
start=$((now - 60))
identity_end=$((now + days * 86400))
[[ -z "$not_before" ]] || start=$(epoch_of --not-before "$not_before")
[[ -z "$not_after" ]] || identity_end=$(epoch_of --not-after "$not_after")
permissions_requested_end=$identity_end
[[ -z "$permissions_not_after" ]] || permissions_requested_end=$(epoch_of --permissions-not-after "$permissions_not_after")
((start < identity_end)) || die "the validity ends before it begins"

ca="$dir/ca"
topic_prefix="lungstream/v1/"

new_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }

make_ca() {  # NAME SUBJECT_CN KEY_USAGE
  new_key "$ca/$1.key"
  openssl req -x509 -new -key "$ca/$1.key" -subj "/O=lungstream/CN=$2" -sha256 \
    -days $((days + 1)) -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,$3" -out "$ca/$1.pem"
}

write_ca_config() {
  mkdir -p "$ca/issued"
  : >"$ca/index.txt"
  echo 1000 >"$ca/serial"
  cat >"$ca/openssl.cnf" <<EOF
[ ca ]
default_ca = identity_ca
[ identity_ca ]
database = $ca/index.txt
new_certs_dir = $ca/issued
serial = $ca/serial
default_md = sha256
policy = any_name
unique_subject = no
email_in_dn = no
[ any_name ]
organizationName = supplied
commonName = supplied
[ identity ]
basicConstraints = critical,CA:FALSE
keyUsage = critical,digitalSignature,keyAgreement
EOF
}

sign_smime() {  # IN OUT: S/MIME signed by the permissions CA, as Cyclone reads it
  openssl smime -sign -text -in "$1" -out "$2" -signer "$ca/permissions_ca.pem" \
    -inkey "$ca/permissions_ca.key"
}

write_governance() {
  cat >"$ca/governance.xml" <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>lungstream/v1/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  sign_smime "$ca/governance.xml" "$ca/governance.p7s"
}

role_topics() {  # ROLE -> "PUBLISH SUBSCRIBE" (comma lists)
  case "$1" in
    server) echo "stream,keyframe,frame,time_reply control,status,breath,breathing_control,time_request" ;;
    headset) echo "control,status,time_request stream,keyframe,frame,time_reply" ;;
    gateway) echo "breath none" ;;
    operator) echo "breathing_control stream,keyframe,frame" ;;
    *) die "--role: '$1' is not server, headset, gateway or operator" ;;
  esac
}

topics_xml() {  # KIND LIST
  [[ "$2" == none ]] && return 0
  echo "        <$1><topics>"
  local t
  for t in ${2//,/ }; do
    [[ "$t" =~ ^[a-z_]+$ ]] || die "topic '$t' is not a lungstream topic name"
    echo "          <topic>$topic_prefix$t</topic>"
  done
  echo "        </topics></$1>"
}

# END (epoch seconds), or the end of the CA certificate CA_PEM when that comes
# first: nothing a CA signs may outlive it (peers would refuse it then).
within_ca() {  # END CA_PEM WHAT
  local ca_end
  ca_end=$(date -u -d "$(openssl x509 -in "$2" -noout -enddate | sed 's/^notAfter=//')" +%s) ||
    die "$2: cannot read its end date"
  if (($1 > ca_end)); then
    echo "make-pki: $3 is cut to end with its CA $2, $(iso "$ca_end") UTC, not $(iso "$1")" >&2
    echo "$ca_end"
  else
    echo "$1"
  fi
}

make_participant() {  # NAME ROLE PUBLISH SUBSCRIBE
  local name="$1" out="$dir/$1"
  [[ "$name" =~ ^[A-Za-z0-9._-]+$ ]] || die "participant name '$name' has characters other than A-Z a-z 0-9 . _ -"
  [[ ! -e "$out" ]] || die "$out exists: not overwritten (remove it to re-issue)"
  local end permissions_end
  end=$(within_ca "$identity_end" "$ca/identity_ca.pem" "the identity of $name")
  permissions_end=$(within_ca "$permissions_requested_end" "$ca/permissions_ca.pem" \
    "the permissions of $name")
  ((start < end && start < permissions_end)) || die "the CAs of $dir end before $name's validity begins"
  mkdir -p "$out"
  new_key "$out/identity_key.pem"
  openssl req -new -key "$out/identity_key.pem" -subj "/O=lungstream/CN=$name" -out "$ca/$name.csr"
  openssl ca -batch -notext -config "$ca/openssl.cnf" -cert "$ca/identity_ca.pem" \
    -keyfile "$ca/identity_ca.key" -extensions identity -startdate "$(asn1 "$start")" \
    -enddate "$(asn1 "$end")" -in "$ca/$name.csr" -out "$out/identity.pem" 2>/dev/null ||
    die "openssl could not sign the identity of $name"
  rm -f "$ca/$name.csr"
  local subject
  subject=$(openssl x509 -in "$out/identity.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>$subject</subject_name>
      <validity>
        <not_before>$(iso "$start")</not_before>
        <not_after>$(iso "$permissions_end")</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
EOF
    topics_xml publish "$3"
    topics_xml subscribe "$4"
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$ca/permissions-$name.xml"
  sign_smime "$ca/permissions-$name.xml" "$out/permissions.p7s"
  cp "$ca/identity_ca.pem" "$ca/permissions_ca.pem" "$ca/governance.p7s" "$out/"
  chmod 600 "$out/identity_key.pem"
  echo "make-pki: $out ($2: publishes ${3//,/ }; subscribes ${4//,/ })"
}

add_one() {  # NAME ROLE, with --publish/--subscribe overriding the role's lists
  local lists
  lists=$(role_topics "$2")
  make_participant "$1" "$2" "${publish:-${lists%% *}}" "${subscribe:-${lists##* }}"
}

umask 077
if [[ -n "$add" ]]; then
  [[ -n "$role" ]] || die "--add needs --role"
  [[ -f "$ca/identity_ca.key" && -f "$ca/permissions_ca.key" && -f "$ca/governance.p7s" ]] ||
    die "$ca: not a PKI made by make-pki.sh (identity_ca.key, permissions_ca.key, governance.p7s missing)"
  add_one "$add" "$role"
  exit 0
fi
[[ -z "$role$publish$subscribe" ]] || die "--role, --publish and --subscribe go with --add"
if [[ -e "$dir" ]] && [[ -n "$(ls -A "$dir" 2>/dev/null)" ]]; then
  die "$dir exists and is not empty: refusing to overwrite a PKI (use --add to add a participant)"
fi
mkdir -p "$ca"
make_ca identity_ca "lungstream identity CA" keyCertSign,cRLSign
# The permissions CA signs the documents itself (S/MIME), so it may sign data.
make_ca permissions_ca "lungstream permissions CA" keyCertSign,cRLSign,digitalSignature
write_ca_config
write_governance
add_one server server
for ((i = 1; i <= headsets; i++)); do add_one "headset-$i" headset; done
add_one gateway gateway
add_one operator operator
echo "make-pki: done; valid $(iso "$start") to $(iso "$identity_end") UTC. Keep $ca private."
