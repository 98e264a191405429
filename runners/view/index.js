// skelseg view, an experiment or sweep folder: the summary table (a row per run, sortable by any
// column), each run's thumbnail and a link to its view. Data: #skelseg-data (runners/view.cpp).
(function () {
  'use strict';
  const status = document.getElementById('status');
  let errors = 0;
  window.addEventListener('error', function (e) {
    status.dataset.errors = String(++errors);
    status.textContent = 'error: ' + e.message;
  });
  const data = JSON.parse(document.getElementById('skelseg-data').textContent);
  document.title = data.title;
  document.getElementById('title').textContent = data.title;
  // The run's identity and its scores first, then everything else in the file's order.
  const first = ['setting', 'name', 'category', 'status', 'parts', 'human_parts', 'one_minus_ri', 'hd', 'gce', 'lce',
    'cd', 'seconds'];
  data.columns = first.filter(function (c) { return data.columns.indexOf(c) >= 0; })
    .concat(data.columns.filter(function (c) { return first.indexOf(c) < 0; }));
  const head = document.querySelector('#runs thead'), body = document.querySelector('#runs tbody');
  const numeric = data.columns.map(function (c) {
    return data.rows.every(function (r) { return r.values[c] === '' || isFinite(Number(r.values[c])); });
  });
  const tr = document.createElement('tr');
  const th0 = document.createElement('th');
  th0.textContent = 'view';
  th0.className = 'text';
  tr.appendChild(th0);
  data.columns.forEach(function (c, i) {
    const th = document.createElement('th');
    th.textContent = c;
    if (!numeric[i]) th.className = 'text';
    th.addEventListener('click', function () { sortBy(i, th); });
    tr.appendChild(th);
  });
  head.appendChild(tr);
  const rows = data.rows.map(function (r) {
    const row = document.createElement('tr');
    if (r.values.status === 'failed') row.className = 'failed';
    const cell = document.createElement('td');
    cell.className = 'thumb';
    if (r.view) {
      const a = document.createElement('a');
      a.href = r.view;
      if (r.thumbnail) {
        const img = document.createElement('img');
        img.src = r.thumbnail;
        img.alt = r.name;
        a.appendChild(img);
      } else {
        a.textContent = 'view';
      }
      cell.appendChild(a);
    }
    row.appendChild(cell);
    data.columns.forEach(function (c, i) {
      const td = document.createElement('td');
      const v = r.values[c];
      td.textContent = numeric[i] && v !== '' && !Number.isInteger(Number(v)) ? Number(v).toFixed(4) : v;
      if (!numeric[i]) td.className = 'text';
      row.appendChild(td);
    });
    body.appendChild(row);
    return { el: row, values: r.values };
  });
  let sorted = -1, ascending = true;
  function sortBy(i, th) {
    ascending = sorted === i ? !ascending : true;
    sorted = i;
    head.querySelectorAll('th').forEach(function (h) { h.classList.remove('sorted-asc', 'sorted-desc'); });
    th.classList.add(ascending ? 'sorted-asc' : 'sorted-desc');
    const c = data.columns[i];
    rows.sort(function (a, b) {
      const x = a.values[c], y = b.values[c];
      if (x === '' || y === '') return (x === '') - (y === '');  // empty cells last either way
      const d = numeric[i] ? Number(x) - Number(y) : x.localeCompare(y);
      return ascending ? d : -d;
    });
    rows.forEach(function (r) { body.appendChild(r.el); });
  }
  status.dataset.rows = String(rows.length);
  status.dataset.ready = '1';
  if (!errors) status.textContent = rows.length + ' runs; click a column to sort, a thumbnail to open the run';
})();
