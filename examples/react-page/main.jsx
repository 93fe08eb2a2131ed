// Two of the chapter's widgets in React 19, which sets a custom element's properties from
// its props (`seed={seed}` sets the element's `seed`) and listens for its events through
// `on` + the event's name (`onekf-run-done`). The page shows what the events report.
import { useState } from 'react';
import { createRoot } from 'react-dom/client';
import 'ekf-slam/widgets/loop-lab';
import 'ekf-slam/widgets/nees-chart';

function App() {
  const [seed, setSeed] = useState(3);
  const [lap, setLap] = useState(null);
  const [band, setBand] = useState(null);
  return (
    <main>
      <h1>EKF SLAM, in React</h1>
      <p>
        The loop lab runs seed {seed}.{' '}
        <button id="next-seed" type="button" onClick={() => setSeed(seed + 1)}>
          Try seed {seed + 1}
        </button>
      </p>
      <ekf-loop-lab seed={seed} laps={1} onekf-lap={(e) => setLap(e.detail)} />
      <p id="lap-report">
        {lap
          ? `Lap ${lap.lap} ended at step ${lap.step}: the map claims ${(100 * lap.readouts.claimedSigmaM).toFixed(1)} cm and is off by ${(100 * lap.readouts.mapRmseM).toFixed(1)} cm.`
          : 'Drive the lab to the end of its lap.'}
      </p>
      <ekf-nees-chart runs={12} seed={5} onekf-run-done={(e) => e.detail.run === 'monteCarlo' && setBand(e.detail.result[0].band)} />
      <p id="band-report">{band ? `The 12-run band is [${band[0].toFixed(2)}, ${band[1].toFixed(2)}].` : 'Run the Monte Carlo.'}</p>
    </main>
  );
}

createRoot(document.getElementById('root')).render(<App />);
