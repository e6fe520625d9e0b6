//! LCM's UDP multicast protocol (lcm-proj/lcm, `udp-multicast-protocol.md`, `udpm_util.h`).
//!
//! A message is a channel name and a payload. One that fits a datagram goes as `LC02`:
//! magic, sequence number (u32, big-endian), the channel NUL-terminated, the payload.
//! Larger ones go as `LC03` fragments: magic, sequence number, the payload's size, the
//! fragment's offset in the payload (u32 each), fragment number and count (u16 each);
//! fragment 0 carries the NUL-terminated channel before its share of the payload.
//!
//! [`Reassembly`] takes datagrams from the wire, one sender's fragments keyed by its
//! address and sequence number, in bounded memory; every datagram it cannot use is
//! counted in [`WireCounters`] and dropped.

use std::collections::HashMap;
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4};
use std::time::{Duration, Instant};

pub(crate) const MAGIC_SHORT: u32 = 0x4c43_3032;
pub(crate) const MAGIC_LONG: u32 = 0x4c43_3033;
/// The largest datagram foresight sends as one `LC02` (LCM's limit on macOS, where the
/// smallest one applies; Linux receivers take up to 65,499 bytes).
pub(crate) const SHORT_MESSAGE_MAX: usize = 1435;
/// Payload bytes per `LC03` fragment (LCM's `LCM_FRAGMENT_MAX_PAYLOAD` on macOS).
pub(crate) const FRAGMENT_MAX_PAYLOAD: usize = 1423;
/// LCM's limit on channel names.
pub(crate) const MAX_CHANNEL: usize = 63;
/// The largest message reassembled.
pub(crate) const MAX_MESSAGE: usize = 4 << 20;
/// Messages in reassembly at once (more: the oldest is dropped).
pub(crate) const MAX_PARTIAL: usize = 64;
/// Bytes in reassembly at once.
pub(crate) const MAX_PARTIAL_BYTES: usize = 16 << 20;
/// A partial message untouched this long is dropped.
pub(crate) const PARTIAL_TIMEOUT: Duration = Duration::from_secs(2);

const SHORT_HEADER: usize = 8;
const LONG_HEADER: usize = 20;

/// `udpm://GROUP:PORT?ttl=N` URLs, parsed where `[lcm] url` is checked.
pub use foresight_adapter::settings::lcm::{BadUrl, UdpmUrl};

/// The datagrams of one message, `LC02` when it fits `SHORT_MESSAGE_MAX`, else `LC03`.
pub fn datagrams(seqno: u32, channel: &str, payload: &[u8]) -> Vec<Vec<u8>> {
    let short = SHORT_HEADER + channel.len() + 1 + payload.len();
    if short <= SHORT_MESSAGE_MAX {
        let mut d = Vec::with_capacity(short);
        d.extend_from_slice(&MAGIC_SHORT.to_be_bytes());
        d.extend_from_slice(&seqno.to_be_bytes());
        d.extend_from_slice(channel.as_bytes());
        d.push(0);
        d.extend_from_slice(payload);
        return vec![d];
    }
    // As lcm_udpm.c: the channel is part of fragment 0's share of FRAGMENT_MAX_PAYLOAD.
    let first = FRAGMENT_MAX_PAYLOAD - (channel.len() + 1);
    let rest = payload.len() - first.min(payload.len());
    let count = 1 + rest.div_ceil(FRAGMENT_MAX_PAYLOAD);
    let mut out = Vec::with_capacity(count);
    let mut offset = 0usize;
    for no in 0..count {
        let share = if no == 0 { first } else { FRAGMENT_MAX_PAYLOAD }.min(payload.len() - offset);
        let mut d = Vec::with_capacity(LONG_HEADER + MAX_CHANNEL + 1 + share);
        d.extend_from_slice(&MAGIC_LONG.to_be_bytes());
        d.extend_from_slice(&seqno.to_be_bytes());
        d.extend_from_slice(&(payload.len() as u32).to_be_bytes());
        d.extend_from_slice(&(offset as u32).to_be_bytes());
        d.extend_from_slice(&(no as u16).to_be_bytes());
        d.extend_from_slice(&(count as u16).to_be_bytes());
        if no == 0 {
            d.extend_from_slice(channel.as_bytes());
            d.push(0);
        }
        d.extend_from_slice(&payload[offset..offset + share]);
        offset += share;
        out.push(d);
    }
    out
}

/// What happened to datagrams that gave no message.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct WireCounters {
    pub datagrams: u64,
    /// Neither `LC02` nor `LC03`, or shorter than a header.
    pub bad_magic: u64,
    /// A header that contradicts itself or the protocol (no channel NUL, a fragment beyond
    /// the message, an oversized message).
    pub malformed: u64,
    /// Fragments of messages dropped before they were complete (timeout, eviction).
    pub fragments_dropped: u64,
    /// Partial messages dropped to bound the memory (more than `MAX_PARTIAL` or `MAX_PARTIAL_BYTES`).
    pub partial_evicted: u64,
    /// Partial messages that timed out.
    pub partial_expired: u64,
}

/// One complete message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    pub channel: String,
    pub payload: Vec<u8>,
}

struct Partial {
    channel: Option<String>,
    data: Vec<u8>,
    seen: Vec<bool>,
    remaining: usize,
    fragments: u64,
    touched: Instant,
}

/// Bounded reassembly of `LC03` fragments (module docs).
#[derive(Default)]
pub struct Reassembly {
    partial: HashMap<(SocketAddr, u32), Partial>,
    bytes: usize,
    pub counters: WireCounters,
}

fn be32(b: &[u8]) -> u32 {
    u32::from_be_bytes(b[..4].try_into().expect("4 bytes"))
}
fn be16(b: &[u8]) -> u16 {
    u16::from_be_bytes(b[..2].try_into().expect("2 bytes"))
}

fn channel_of(bytes: &[u8]) -> Option<(String, usize)> {
    let nul = bytes.iter().take(MAX_CHANNEL + 1).position(|&b| b == 0)?;
    let channel = std::str::from_utf8(&bytes[..nul]).ok()?.to_owned();
    Some((channel, nul + 1))
}

impl Reassembly {
    /// Takes one datagram from `from`; returns the message it completes, if any.
    pub fn push(&mut self, from: SocketAddr, datagram: &[u8], now: Instant) -> Option<Message> {
        self.counters.datagrams += 1;
        self.expire(now);
        if datagram.len() < SHORT_HEADER {
            self.counters.bad_magic += 1;
            return None;
        }
        match be32(datagram) {
            MAGIC_SHORT => match channel_of(&datagram[SHORT_HEADER..]) {
                Some((channel, used)) => Some(Message { channel, payload: datagram[SHORT_HEADER + used..].to_vec() }),
                None => {
                    self.counters.malformed += 1;
                    None
                }
            },
            MAGIC_LONG if datagram.len() >= LONG_HEADER => self.fragment(from, datagram, now),
            MAGIC_LONG => {
                self.counters.malformed += 1;
                None
            }
            _ => {
                self.counters.bad_magic += 1;
                None
            }
        }
    }

    fn fragment(&mut self, from: SocketAddr, d: &[u8], now: Instant) -> Option<Message> {
        let (seqno, size, offset) = (be32(&d[4..]), be32(&d[8..]) as usize, be32(&d[12..]) as usize);
        let (no, count) = (be16(&d[16..]) as usize, be16(&d[18..]) as usize);
        let mut body = &d[LONG_HEADER..];
        let mut channel = None;
        if no == 0 {
            let Some((c, used)) = channel_of(body) else {
                self.counters.malformed += 1;
                return None;
            };
            channel = Some(c);
            body = &body[used..];
        }
        if size > MAX_MESSAGE || count == 0 || no >= count || offset + body.len() > size || body.is_empty() {
            self.counters.malformed += 1;
            return None;
        }
        let key = (from, seqno);
        let fits = self.partial.get(&key).is_some_and(|p| p.data.len() == size && p.seen.len() == count);
        if !fits {
            if let Some(old) = self.partial.remove(&key) {
                // The same sender and number with another shape: the old one is dropped.
                self.drop_partial(old);
                self.counters.partial_evicted += 1;
            }
            self.make_room(size);
            self.bytes += size;
            let p = Partial {
                channel: None,
                data: vec![0; size],
                seen: vec![false; count],
                remaining: count,
                fragments: 0,
                touched: now,
            };
            self.partial.insert(key, p);
        }
        let p = self.partial.get_mut(&key).expect("inserted above");
        p.touched = now;
        if p.seen[no] {
            self.counters.malformed += 1;
            return None;
        }
        p.seen[no] = true;
        p.remaining -= 1;
        p.fragments += 1;
        p.data[offset..offset + body.len()].copy_from_slice(body);
        if channel.is_some() {
            p.channel = channel;
        }
        if p.remaining > 0 {
            return None;
        }
        let p = self.partial.remove(&key).expect("present");
        self.bytes -= p.data.len();
        let channel = p.channel.expect("fragment 0 carries the channel and was seen");
        Some(Message { channel, payload: p.data })
    }

    fn drop_partial(&mut self, p: Partial) {
        self.bytes -= p.data.len();
        self.counters.fragments_dropped += p.fragments;
    }

    /// Evicts the oldest partial messages until `size` more bytes and one more message fit.
    fn make_room(&mut self, size: usize) {
        while !self.partial.is_empty() && (self.partial.len() >= MAX_PARTIAL || self.bytes + size > MAX_PARTIAL_BYTES) {
            let oldest = *self.partial.iter().min_by_key(|(_, p)| p.touched).map(|(k, _)| k).expect("not empty");
            let p = self.partial.remove(&oldest).expect("present");
            self.drop_partial(p);
            self.counters.partial_evicted += 1;
        }
    }

    fn expire(&mut self, now: Instant) {
        let old: Vec<_> = self
            .partial
            .iter()
            .filter(|(_, p)| now.duration_since(p.touched) > PARTIAL_TIMEOUT)
            .map(|(k, _)| *k)
            .collect();
        for k in old {
            let p = self.partial.remove(&k).expect("present");
            self.drop_partial(p);
            self.counters.partial_expired += 1;
        }
    }

    /// Partial messages held.
    pub fn pending(&self) -> usize {
        self.partial.len()
    }
}

/// [`std_socket`], for tokio.
pub fn socket(url: &UdpmUrl) -> std::io::Result<tokio::net::UdpSocket> {
    let s = std_socket(url)?;
    s.set_nonblocking(true)?;
    tokio::net::UdpSocket::from_std(s)
}

/// A UDP socket joined to the URL's group, as LCM's C library makes it: bound to the
/// port on all interfaces with address reuse (so that every LCM program on the host
/// receives), multicast loopback on, the URL's TTL.
pub fn std_socket(url: &UdpmUrl) -> std::io::Result<std::net::UdpSocket> {
    use socket2::{Domain, Protocol, Socket, Type};
    let s = Socket::new(Domain::IPV4, Type::DGRAM, Some(Protocol::UDP))?;
    s.set_reuse_address(true)?;
    #[cfg(unix)]
    s.set_reuse_port(true)?;
    s.bind(&SocketAddrV4::new(Ipv4Addr::UNSPECIFIED, url.port).into())?;
    s.join_multicast_v4(&url.group, &Ipv4Addr::UNSPECIFIED)?;
    s.set_multicast_loop_v4(true)?;
    s.set_multicast_ttl_v4(url.ttl)?;
    Ok(s.into())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from() -> SocketAddr {
        "127.0.0.1:5000".parse().unwrap()
    }

    #[test]
    fn urls_parse_as_lcm_writes_them() {
        assert_eq!("udpm://239.255.76.67:7667?ttl=0".parse::<UdpmUrl>().unwrap(), UdpmUrl::default());
        let u: UdpmUrl = "udpm://239.1.2.3:9000?ttl=1".parse().unwrap();
        assert_eq!((u.group, u.port, u.ttl), (Ipv4Addr::new(239, 1, 2, 3), 9000, 1));
        for bad in ["tcpq://x", "udpm://10.0.0.1:7667", "udpm://239.1.1.1:x", "udpm://239.1.1.1:1?color=red"] {
            assert!(bad.parse::<UdpmUrl>().is_err(), "{bad}");
        }
    }

    #[test]
    fn a_short_message_is_one_lc02_datagram_byte_for_byte() {
        let d = datagrams(7, "CH", b"xyz");
        assert_eq!(d, vec![b"LC02\0\0\0\x07CH\0xyz".to_vec()]);
        let mut r = Reassembly::default();
        let m = r.push(from(), &d[0], Instant::now()).unwrap();
        assert_eq!((m.channel.as_str(), m.payload.as_slice()), ("CH", &b"xyz"[..]));
    }

    #[test]
    fn a_large_message_is_fragmented_and_reassembled_in_any_order() {
        let payload: Vec<u8> = (0..6000u32).map(|i| (i * 7 % 251) as u8).collect();
        let mut d = datagrams(42, "FORESIGHT_lab_BELIEFS", &payload);
        // 6000 bytes: fragment 0 holds 1423 - 22, then ceil((6000 - 1401) / 1423) = 4 more.
        assert_eq!(d.len(), 5);
        assert!(d.iter().all(|x| x.len() <= LONG_HEADER + FRAGMENT_MAX_PAYLOAD && x.starts_with(b"LC03")));
        d.reverse();
        let mut r = Reassembly::default();
        let now = Instant::now();
        let got: Vec<_> = d.iter().filter_map(|x| r.push(from(), x, now)).collect();
        assert_eq!(got, vec![Message { channel: "FORESIGHT_lab_BELIEFS".into(), payload }]);
        assert_eq!(r.pending(), 0);
    }

    #[test]
    fn bad_datagrams_are_counted_never_a_panic() {
        let mut r = Reassembly::default();
        let now = Instant::now();
        assert!(r.push(from(), b"LC0", now).is_none());
        assert!(r.push(from(), b"XXXX\0\0\0\x01C\0p", now).is_none());
        assert_eq!(r.counters.bad_magic, 2);
        // No NUL after the channel.
        assert!(r.push(from(), b"LC02\0\0\0\x01CHANNEL", now).is_none());
        // Truncated long header.
        assert!(r.push(from(), b"LC03\0\0\0\x01\0\0", now).is_none());
        assert_eq!(r.counters.malformed, 2);
        // A fragment beyond its message, and a fragment number beyond the count.
        let mut f = datagrams(1, "C", &[1u8; 3000]).remove(1);
        f[12..16].copy_from_slice(&5000u32.to_be_bytes());
        assert!(r.push(from(), &f, now).is_none());
        let mut f = datagrams(1, "C", &[1u8; 3000]).remove(1);
        f[16..18].copy_from_slice(&9u16.to_be_bytes());
        assert!(r.push(from(), &f, now).is_none());
        assert_eq!(r.counters.malformed, 4);
        // Every prefix of every fragment is taken without a panic.
        for d in datagrams(3, "C", &[9u8; 4000]) {
            for cut in 0..d.len() {
                r.push(from(), &d[..cut], now);
            }
        }
    }

    #[test]
    fn a_fragment_flood_stays_bounded_and_stale_partials_expire() {
        let mut r = Reassembly::default();
        let now = Instant::now();
        // Fragment 0 of 1000 different messages of 1 MiB each, none completed.
        for seq in 0..1000u32 {
            let d = datagrams(seq, "C", &vec![0u8; 1 << 20]).remove(0);
            assert!(r.push(from(), &d, now).is_none());
        }
        assert!(r.pending() <= MAX_PARTIAL);
        assert!(r.bytes <= MAX_PARTIAL_BYTES);
        assert_eq!(r.counters.partial_evicted, 1000 - r.pending() as u64);
        // Later, one datagram expires them all.
        let later = now + PARTIAL_TIMEOUT + Duration::from_millis(1);
        r.push(from(), b"LC02\0\0\0\x01C\0", later);
        assert_eq!(r.pending(), 0);
        assert_eq!(r.counters.fragments_dropped, 1000);
    }
}
