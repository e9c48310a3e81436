// SPDX-License-Identifier: MIT
// Decodes every PDU of an auvsim DIS log (pcap, raw IPv4) with the NPS
// Open-DIS JavaScript codec (npm open-dis, its DIS 7 build) and prints one
// JSON line per PDU: the fields dis_check.py compares with the run's CSV.
// Usage: node dis_opendis.js OPEN_DIS_DIR LOG.pcap
'use strict';
const fs = require('fs');
const path = require('path');
const dis = require(path.join(process.argv[2], 'dist', 'dis7.min.js'));
const buf = fs.readFileSync(process.argv[3]);
const le = buf.readUInt32LE(0) === 0xa1b2c3d4;
const u32 = (o) => (le ? buf.readUInt32LE(o) : buf.readUInt32BE(o));
const linktype = u32(20);
if (linktype !== 101 && linktype !== 228 && linktype !== 12) {
  console.error('link type ' + linktype + ' is not raw IPv4');
  process.exit(1);
}
const factory = new dis.PduFactory();
let at = 24;
let count = 0;
while (at + 16 <= buf.length) {
  const caplen = u32(at + 8);
  const pkt = buf.subarray(at + 16, at + 16 + caplen);
  at += 16 + caplen;
  const ihl = (pkt[0] & 15) * 4;
  const payload = pkt.subarray(ihl + 8);
  const ab = payload.buffer.slice(payload.byteOffset, payload.byteOffset + payload.length);
  const pdu = factory.createPdu(ab);
  if (!pdu) continue;
  const rec = { type: pdu.pduType, version: pdu.protocolVersion,
                ts: (pdu.timestamp >>> 1) * 3600 / 2147483648 };
  if (pdu.pduType === 1) {
    const t = pdu.entityType;
    rec.site = pdu.entityID.siteID;
    rec.app = pdu.entityID.applicationID;
    rec.entity = pdu.entityID.entityID;
    rec.etype = [t.entityKind, t.domain, t.country, t.category, t.subcategory];
    rec.loc = [pdu.entityLocation.x, pdu.entityLocation.y, pdu.entityLocation.z];
    rec.vel = [pdu.entityLinearVelocity.x, pdu.entityLinearVelocity.y, pdu.entityLinearVelocity.z];
    rec.ori = [pdu.entityOrientation.psi, pdu.entityOrientation.theta, pdu.entityOrientation.phi];
    rec.drm = pdu.deadReckoningParameters.deadReckoningAlgorithm;
    rec.deactivated = ((pdu.entityAppearance >>> 23) & 1) === 1;
    rec.marking = pdu.marking.characters.filter((c) => c > 0).map((c) => String.fromCharCode(c)).join('');
  } else if (pdu.pduType === 4) {
    rec.issuing = [pdu.issuingEntityID.siteID, pdu.issuingEntityID.applicationID, pdu.issuingEntityID.entityID];
    rec.mass = pdu.mass;
  }
  console.log(JSON.stringify(rec));
  count++;
}
console.error('open-dis decoded ' + count + ' PDUs');
