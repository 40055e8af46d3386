// uvdose dashboard: loads the state once from the JSON API, then follows /api/v1/events.
'use strict';

const token = new URLSearchParams(location.search).get('token');
const withToken = (url) => token ? url + (url.includes('?') ? '&' : '?') + 'token=' + encodeURIComponent(token) : url;
const $ = (id) => document.getElementById(id);
const fmt = (v, digits = 3) => (v === null || v === undefined) ? '–' : Number(v).toFixed(digits);
const curve = [];  // today's minutes: {t, g, d, b}
let lastDay = null;

// WHO UV index categories and colours.
function uviBand(uvi) {
  if (uvi < 3) return ['Low', '#289500'];
  if (uvi < 6) return ['Moderate', '#c7b800'];
  if (uvi < 8) return ['High', '#f85900'];
  if (uvi < 11) return ['Very high', '#d8001d'];
  return ['Extreme', '#6b49c8'];
}

function showMinute(m) {
  if (!m) return;
  const uvi = m.uvi;
  const box = $('uvi-box');
  if (uvi === null) {
    $('uvi-value').textContent = '–';
    $('uvi-band').textContent = m.status;
    box.style.background = '#888';
    box.setAttribute('aria-label', 'UV index unknown this minute (' + m.status + ')');
  } else {
    const [band, colour] = uviBand(uvi);
    $('uvi-value').textContent = uvi.toFixed(1);
    $('uvi-band').textContent = band;
    box.style.background = colour;
    box.setAttribute('aria-label', 'UV index ' + uvi.toFixed(1) + ', ' + band);
  }
  $('minute-time').textContent = new Date(m.time).toLocaleString();
  $('sun-elevation').textContent = fmt(m.sun.elevation_deg, 1) + '°';
  $('global').textContent = fmt(m.components.global_wm2, 4) + ' W/m²';
  $('diffuse').textContent = fmt(m.components.diffuse_wm2, 4) + ' W/m²';
  $('direct').textContent = fmt(m.components.direct_normal_wm2, 4) + ' W/m²';
  addToCurve(m);
}

function addToCurve(m) {
  const day = m.time.slice(0, 10);
  if (lastDay && day !== lastDay) curve.length = 0;
  lastDay = day;
  const mu = Math.max(0, Math.cos(m.sun.zenith_deg * Math.PI / 180));
  if (curve.length && curve[curve.length - 1].t >= m.minute_utc_s) return;
  curve.push({t: m.minute_utc_s, g: m.components.global_wm2, d: m.components.diffuse_wm2, b: m.components.direct_normal_wm2 * mu});
  drawCurve();
}

function drawCurve() {
  const c = $('uv-chart');
  const ctx = c.getContext('2d');
  const w = c.width, h = c.height, pad = 36;
  ctx.clearRect(0, 0, w, h);
  if (!curve.length) return;
  const t0 = curve[0].t, t1 = Math.max(t0 + 3600, curve[curve.length - 1].t);
  const ymax = Math.max(0.01, ...curve.map((p) => p.g)) * 1.1;
  ctx.strokeStyle = '#ccc';
  ctx.fillStyle = '#555';
  ctx.font = '12px sans-serif';
  for (let i = 0; i <= 4; i++) {
    const y = h - pad - (h - 2 * pad) * i / 4;
    ctx.beginPath(); ctx.moveTo(pad, y); ctx.lineTo(w - 8, y); ctx.stroke();
    ctx.fillText((ymax * i / 4 * 40).toFixed(1), 4, y + 4);  // in UVI units
  }
  ctx.fillText('UVI', 4, 14);
  const x = (t) => pad + (w - pad - 8) * (t - t0) / (t1 - t0);
  const y = (v) => h - pad - (h - 2 * pad) * v / ymax;
  for (const [key, colour] of [['g', '#6b49c8'], ['d', '#1f9e89'], ['b', '#f07f13']]) {
    ctx.strokeStyle = colour;
    ctx.lineWidth = 2;
    ctx.beginPath();
    curve.forEach((p, i) => (i ? ctx.lineTo(x(p.t), y(p[key])) : ctx.moveTo(x(p.t), y(p[key]))));
    ctx.stroke();
  }
  ctx.fillStyle = '#555';
  ctx.fillText(new Date(t0 * 1000).toLocaleTimeString([], {hour: '2-digit', minute: '2-digit'}), pad, h - 12);
  ctx.fillText(new Date(curve[curve.length - 1].t * 1000).toLocaleTimeString([], {hour: '2-digit', minute: '2-digit'}), w - 60, h - 12);
}

function profileCard(p) {
  let card = document.getElementById('profile-' + p.name);
  if (!card) {
    card = document.createElement('section');
    card.className = 'card profile';
    card.id = 'profile-' + p.name;
    card.setAttribute('aria-labelledby', 'profile-title-' + p.name);
    card.innerHTML = `<h2 id="profile-title-${p.name}"></h2><p class="meta"></p>
      <div class="maps">
        <img alt="False-colour dose map, front view" data-view="front">
        <img alt="False-colour dose map, back view" data-view="back">
      </div><ul class="zones" aria-label="Dose per zone"></ul>`;
    $('profiles').appendChild(card);
  }
  card.querySelector('h2').textContent = p.name;
  card.querySelector('.meta').textContent = `${p.description || ''} · skin type ${p.skin_type} (MED ${p.med_jm2} J/m²) · ` +
      (p.outdoors ? 'outdoors: ' + p.period : 'indoors');
  return card;
}

function showProfiles(profiles, minute) {
  for (const p of profiles) {
    const card = profileCard(p);
    for (const img of card.querySelectorAll('.maps img')) {
      img.src = withToken(`/api/v1/profiles/${encodeURIComponent(p.name)}/map.png?view=${img.dataset.view}&m=${minute ? minute.minute_utc_s : 0}`);
    }
    const list = card.querySelector('.zones');
    list.innerHTML = '';
    const zones = [...p.zones].sort((a, b) => b.total_jm2 - a.total_jm2);
    for (const z of zones) {
      const threshold = z.thresholds.length ? Math.min(...z.thresholds.map((t) => t.threshold_jm2)) : p.med_jm2;
      const scale = Math.max(threshold, z.total_jm2) * 1.15;
      const li = document.createElement('li');
      li.dataset.zone = z.zone;
      li.innerHTML = `<span class="name"></span><span class="bar" role="meter" aria-valuemin="0"><span class="fill"></span><span class="mark"></span></span><span class="value"></span>`;
      li.querySelector('.name').textContent = z.zone.replace(/_/g, ' ');
      const bar = li.querySelector('.bar');
      bar.setAttribute('aria-valuemax', threshold.toFixed(0));
      bar.setAttribute('aria-valuenow', z.total_jm2.toFixed(0));
      bar.setAttribute('aria-label', `${z.zone}: ${z.total_jm2.toFixed(0)} of ${threshold.toFixed(0)} J/m²`);
      const fill = li.querySelector('.fill');
      fill.style.width = (100 * z.total_jm2 / scale) + '%';
      if (z.total_jm2 >= threshold) fill.classList.add('over');
      li.querySelector('.mark').style.left = (100 * threshold / scale) + '%';
      li.querySelector('.value').textContent = z.total_jm2.toFixed(0) + ' J/m²';
      list.appendChild(li);
      const next = z.thresholds.find((t) => !t.reached && t.minutes_to_threshold !== null);
      if (next) {
        const ttt = document.createElement('li');
        ttt.className = 'ttt';
        ttt.textContent = `${next.rule}: in about ${Math.round(next.minutes_to_threshold)} min at the current rate`;
        list.appendChild(ttt);
      }
    }
  }
}

async function refreshAlerts() {
  try {
    const r = await fetch(withToken('/api/v1/alerts?active=1&limit=20'));
    const {alerts} = await r.json();
    const ul = $('alerts');
    ul.innerHTML = '';
    if (!alerts.length) ul.innerHTML = '<li class="none">none</li>';
    for (const a of alerts) {
      const li = document.createElement('li');
      li.textContent = `${new Date(a.time).toLocaleTimeString()} · ${a.message}`;
      ul.appendChild(li);
    }
  } catch (e) { /* the stream status line says when the daemon is away */ }
}

async function loadToday() {
  const status = await (await fetch(withToken('/api/v1/status'))).json();
  $('station-name').textContent = 'uvdose · ' + status.station.name;
  document.title = 'uvdose: ' + status.station.name;
  const hist = await (await fetch(withToken('/api/v1/history?limit=1440'))).json();
  const today = hist.minutes.length ? hist.minutes[hist.minutes.length - 1].time.slice(0, 10) : null;
  for (const m of hist.minutes) if (m.time.slice(0, 10) === today) addToCurve(m);
  const {profiles} = await (await fetch(withToken('/api/v1/profiles'))).json();
  const current = await fetch(withToken('/api/v1/current'));
  const minute = current.ok ? await current.json() : null;
  if (minute) showMinute(minute);
  showProfiles(profiles, minute);
  refreshAlerts();
}

function follow() {
  const es = new EventSource(withToken('/api/v1/events'));
  es.onopen = () => { $('connection').textContent = 'live'; };
  es.onerror = () => { $('connection').textContent = 'reconnecting…'; };
  es.addEventListener('minute', (ev) => {
    const {minute, profiles} = JSON.parse(ev.data);
    showMinute(minute);
    showProfiles(profiles, minute);
    $('connection').textContent = 'live · last update ' + new Date().toLocaleTimeString();
  });
  es.addEventListener('alert', () => refreshAlerts());
}

loadToday().catch((e) => { $('connection').textContent = 'cannot load: ' + e; }).finally(follow);
