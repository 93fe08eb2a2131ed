// The theme imports the widgets once for every page. VitePress also runs this module on
// the server when it renders the pages: there the import defines nothing (no browser),
// and in the browser it defines every element.
import DefaultTheme from 'vitepress/theme';
import 'ekf-slam/widgets';

export default DefaultTheme;
