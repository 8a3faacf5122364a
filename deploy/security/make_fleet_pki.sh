#!/usr/bin/env bash
# Makes the DDS Security material of a v2v fleet with openssl (OMG DDS Security 1.1,
# builtin PKI-DH / Access-Permissions / AES-GCM-GMAC, read by both Cyclone DDS and Fast DDS).
#
#   deploy/security/make_fleet_pki.sh OUT_DIR [NUM_VEHICLES | ID,ID,...] [--test-identities]
#
# Vehicles are named by actor id: NUM_VEHICLES makes vehicle_0..vehicle_<N-1>, a list makes
# exactly those (v2v fleet --secure passes its SDVs' ids).
# OUT_DIR/
#   ca.pem ca.key            the fleet CA (identity CA and permissions CA are the same)
#   governance.xml/.p7s      domain rules, signed by the CA
#   <identity>/cert.pem key.pem permissions.xml permissions.p7s
#     vehicle_<i>            publishes v2v_features / v2v_lidar / v2v_detections /
#                            v2v_shared_outputs only in partition sdv_<i> (its DDS identity:
#                            a vehicle cannot write as another), subscribes to every v2v topic
#     fleet_manager          publishes v2v_fleet_control (partition fleet_control), subscribes all
#     observer               subscribes to every v2v topic, publishes nothing
#   cyclonedds_<identity>.xml  a Cyclone DDS config with the Security section for that identity
#                            (for your own Cyclone programs: CYCLONEDDS_URI=file://...)
# --test-identities adds the attackers the tests use: rogue/ (a second CA and a vehicle_0 it
# signed, with permissions signed by that CA), vehicle_expired (fleet CA, certificate valid
# 2020-2021 only).
#
# Idempotent: an existing CA is reused, so certificates already handed out stay valid.
set -euo pipefail

usage() { sed -n "2,27p" "$0" | sed 's/^# \{0,1\}//'; }
[[ $# -ge 1 && "$1" != "-h" && "$1" != "--help" ]] || { usage; exit 2; }
OUT=$1
N=${2:-16}
TEST_IDS=0
for a in "${@:3}"; do [[ "$a" == "--test-identities" ]] && TEST_IDS=1; done
if [[ "$N" =~ ^[0-9]+$ ]] && (( N >= 1 && N <= 256 )); then
  IDS=$(seq 0 $((N - 1)))
elif [[ "$N" =~ ^[0-9]+(,[0-9]+)*$ ]]; then
  IDS=${N//,/ }
else
  echo "second argument: NUM_VEHICLES (1..256) or a comma-separated id list, got '$N'" >&2; exit 2
fi
command -v openssl >/dev/null || { echo "openssl not found (apt-get install openssl)" >&2; exit 1; }

mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
ORG="v2v fleet"
DOMAINS='<domains><id_range><min>0</min><max>230</max></id_range></domains>'
# Patterns, so that runs isolated by a topic suffix (v2v fleet --topic-suffix) stay covered.
TOPICS_OUT='<topic>v2v_features*</topic><topic>v2v_lidar*</topic><topic>v2v_detections*</topic><topic>v2v_shared_outputs*</topic>'
ALL_TOPICS='<topic>v2v_*</topic>'

make_ca() {  # dir cn
  local dir=$1 cn=$2
  mkdir -p "$dir"
  [[ -f "$dir/ca.pem" ]] && return 0
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/ca.key" 2>/dev/null
  openssl req -x509 -new -key "$dir/ca.key" -sha256 -days 3650 -subj "/O=$ORG/CN=$cn" -out "$dir/ca.pem"
}

# S/MIME clear-signed with the CA, the format both vendors' Access-Permissions plugins read.
sign_doc() {  # ca_dir in out
  openssl smime -sign -text -in "$2" -out "$3" -signer "$1/ca.pem" -inkey "$1/ca.key"
}

make_identity() {  # ca_dir name [startdate enddate]
  local ca=$1 name=$2 dir="$1/$2"
  mkdir -p "$dir"
  [[ -f "$dir/cert.pem" ]] && return 0
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2>/dev/null
  openssl req -new -key "$dir/key.pem" -subj "/O=$ORG/CN=$name" -out "$dir/req.csr"
  if [[ $# -ge 4 ]]; then
    # A certificate with a validity window in the past needs `openssl ca` (x509 -req has no
    # start date in OpenSSL 3.0).
    local db; db=$(mktemp -d)
    touch "$db/index.txt"
    printf '[ca]\ndefault_ca=c\n[c]\ndatabase=%s/index.txt\nnew_certs_dir=%s\nserial=%s/serial\ndefault_md=sha256\npolicy=p\n[p]\ncommonName=supplied\norganizationName=supplied\n' \
      "$db" "$db" "$db" > "$db/ca.cnf"
    echo 01 > "$db/serial"
    openssl ca -batch -config "$db/ca.cnf" -cert "$ca/ca.pem" -keyfile "$ca/ca.key" -in "$dir/req.csr" \
      -out "$dir/cert.pem" -startdate "$3" -enddate "$4" -notext 2>/dev/null
    rm -rf "$db"
  else
    openssl x509 -req -in "$dir/req.csr" -CA "$ca/ca.pem" -CAkey "$ca/ca.key" -CAcreateserial -sha256 \
      -days 3650 -out "$dir/cert.pem" 2>/dev/null
  fi
  rm -f "$dir/req.csr"
}

make_permissions() {  # ca_dir name publish_xml
  local ca=$1 name=$2 publish=$3 dir="$1/$2"
  cat > "$dir/permissions.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name,O=$ORG</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2040-01-01T00:00:00</not_after></validity>
      <allow_rule>
        $DOMAINS
        $publish
        <subscribe><topics>$ALL_TOPICS</topics><partitions><partition>*</partition></partitions></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  sign_doc "$ca" "$dir/permissions.xml" "$dir/permissions.p7s"
}

make_governance() {  # ca_dir
  cat > "$1/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $DOMAINS
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  sign_doc "$1" "$1/governance.xml" "$1/governance.p7s"
}

# deploy/dds/cyclonedds.xml (the fleet's own config) with the Security section for <identity>
# added to its Domain: what a Cyclone program outside v2v needs to join a secure fleet.
cyclone_xml() {  # ca_dir name
  local ca=$1 name=$2 lib=/usr/lib/x86_64-linux-gnu/libddsc0debian
  local base; base="$(cd "$(dirname "$0")/.." && pwd)/dds/cyclonedds.xml"
  [[ -f "$base" ]] || { echo "missing $base" >&2; exit 1; }
  local section
  section=$(cat <<EOF
    <Security>
      <Authentication>
        <Library path="$lib/libdds_security_auth.so" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:$ca/ca.pem</IdentityCA>
        <IdentityCertificate>file:$ca/$name/cert.pem</IdentityCertificate>
        <PrivateKey>file:$ca/$name/key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="$lib/libdds_security_ac.so" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:$ca/ca.pem</PermissionsCA>
        <Governance>file:$ca/governance.p7s</Governance>
        <Permissions>file:$ca/$name/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="$lib/libdds_security_crypto.so" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
EOF
)
  awk -v sec="$section" '/<\/Domain>/ { print sec } { print }' "$base" > "$ca/cyclonedds_$name.xml"
}

make_ca "$OUT" "v2v fleet CA"
make_governance "$OUT"
for i in $IDS; do
  make_identity "$OUT" "vehicle_$i"
  make_permissions "$OUT" "vehicle_$i" "<publish><topics>$TOPICS_OUT</topics><partitions><partition>sdv_$i</partition></partitions></publish>"
done
make_identity "$OUT" fleet_manager
make_permissions "$OUT" fleet_manager "<publish><topics><topic>v2v_fleet_control*</topic></topics><partitions><partition>fleet_control</partition></partitions></publish>"
make_identity "$OUT" observer
make_permissions "$OUT" observer ""
cyclone_xml "$OUT" observer

if (( TEST_IDS )); then
  make_ca "$OUT/rogue" "rogue CA"
  make_governance "$OUT/rogue"
  make_identity "$OUT/rogue" vehicle_0
  make_permissions "$OUT/rogue" vehicle_0 "<publish><topics>$TOPICS_OUT</topics><partitions><partition>sdv_0</partition></partitions></publish>"
  make_identity "$OUT" vehicle_expired 20200101000000Z 20210101000000Z
  make_permissions "$OUT" vehicle_expired "<publish><topics>$TOPICS_OUT</topics><partitions><partition>sdv_0</partition></partitions></publish>"
fi
chmod 600 "$OUT"/ca.key "$OUT"/*/key.pem; ((TEST_IDS)) && chmod 600 "$OUT"/rogue/ca.key "$OUT"/rogue/*/key.pem
echo "fleet PKI in $OUT: CA, governance, vehicles $(echo $IDS | tr ' ' ','), fleet_manager, observer$( ((TEST_IDS)) && echo ', test identities')"
